//! `vmc reach`: targets reached with a trained map, learning off.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use runs::format;
use runs::reaching::{self, DEFAULT_CORRECTIONS, ReachOptions, Status};

/// `vmc reach`'s arguments.
#[derive(clap::Args)]
#[command(
    group(clap::ArgGroup::new("what").required(true).args(["target", "targets"])),
    after_help = "Exit codes: 0 every target reached; 3 some target not reached (its row's status \
                  says why: target_unseen, lost or out_of_reach); 1 bad input (the map, config or \
                  targets file), the reason on stderr; 2 a usage error."
)]
pub struct Args {
    /// A map written by `vmc train` (it holds the setup it was trained on).
    #[arg(long)]
    pub map: PathBuf,
    /// Use this setup instead of the map's own; its arm and cameras must be the map's. A map
    /// whose trainer kept no setup needs it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The target, metres: X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub target: Option<[f64; 3]>,
    /// A CSV file of targets with the header x,y,z (metres): one output row per target, in
    /// order, whatever becomes of each (CSV, or JSON lines with --json).
    #[arg(long, value_name = "FILE")]
    pub targets: Option<PathBuf>,
    /// Visual corrections after the gross move, at most: each moves by the winner's A_s times
    /// what the cameras still see between target and end effector, and is undone (ending the
    /// reach) when it does not bring them closer. 1 is the paper's reach (eq. 1); 0 the gross
    /// move alone. The default, 3, takes a trained map of the paper's setup from about 0.2% of D
    /// to about 0.001% on held-out targets.
    #[arg(long, value_name = "K", default_value_t = DEFAULT_CORRECTIONS)]
    pub corrections: usize,
    /// Stop correcting once the cameras see the end effector within MM millimetres' worth of
    /// the target (to first order, in the cameras' least sensitive direction).
    #[arg(long, value_name = "MM")]
    pub until: Option<f64>,
    /// Machine-readable output: one JSON object per target (target, status, winner,
    /// gross_posture, final_posture, final_position, error_m, error_fraction_of_d,
    /// gross_error_m, corrections, stop, errors_m, warnings), null where a number does not
    /// exist.
    #[arg(long)]
    pub json: bool,
}

/// The exit code of a batch in which some target was not reached (each row says why).
pub const SOME_NOT_REACHED: u8 = 3;

/// Reaches every target; one line (or row) per target, in order.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Args {
        map,
        config,
        target,
        targets,
        corrections,
        until,
        json,
    } = args;
    let options = ReachOptions {
        corrections,
        until_m: until.map(|mm| mm / 1000.0),
    };
    options.validate()?;
    let _span = tracing::info_span!("reach").entered();
    let loaded = load_map(&map, config.as_deref())?;
    let points = match (&targets, target) {
        (Some(file), _) => runs::maps::read_targets(file)?,
        (None, Some(t)) => vec![t],
        (None, None) => unreachable!("clap requires --target or --targets"),
    };
    let d = loaded.setup.config.work_space.linear_dimension();
    let joints = loaded.network.joints();
    let mut csv = (targets.is_some() && !json).then(|| csv::Writer::from_writer(std::io::stdout()));
    if let Some(w) = &mut csv {
        w.write_record(csv_header(joints))?;
    }
    let mut reacher = reaching::Reacher::new(&loaded);
    let mut missed = 0;
    for p in points {
        let r = reacher.reach(p, &options)?;
        missed += usize::from(!r.status.reached());
        if json {
            println!("{}", serde_json::to_string(&r)?);
        } else if let Some(w) = &mut csv {
            w.write_record(csv_row(&r, joints))?;
        } else {
            // The map's own warnings were given once, above.
            for w in r.warnings.iter().skip(loaded.warnings.len()) {
                tracing::warn!("{w}");
            }
            print_reach(&r, d);
        }
    }
    if let Some(mut w) = csv {
        w.flush()?;
    }
    Ok(if missed == 0 {
        ExitCode::SUCCESS
    } else {
        tracing::warn!("{missed} target(s) not reached (see their status)");
        ExitCode::from(SOME_NOT_REACHED)
    })
}

/// The map (with `config` as its setup, if given), logged, with its warnings given once.
fn load_map(map: &Path, config: Option<&Path>) -> anyhow::Result<runs::maps::Map> {
    let loaded = runs::maps::load(map, config)?;
    tracing::info!(
        map = %map.display(),
        setup = %loaded.setup.config.name,
        joints = loaded.network.joints(),
        from = if config.is_some() { "--config" } else { "the map" },
        "map loaded"
    );
    for w in &loaded.warnings {
        tracing::warn!("{}: {w}", map.display());
    }
    Ok(loaded)
}

/// The CSV output's header, for an arm of `joints` joints.
fn csv_header(joints: usize) -> Vec<String> {
    let mut header: Vec<String> = [
        "x",
        "y",
        "z",
        "status",
        "winner",
        "error_m",
        "error_fraction_of_d",
        "gross_error_m",
        "corrections",
    ]
    .map(String::from)
    .to_vec();
    header.extend(["final_x", "final_y", "final_z"].map(String::from));
    header.extend((0..joints).map(|j| format!("theta_{j}")));
    header.push("warnings".into());
    header
}

/// One reach as a CSV row: an empty cell where a number does not exist.
fn csv_row(r: &reaching::ReachReport, joints: usize) -> Vec<String> {
    let cell = |x: Option<f64>| x.map_or_else(String::new, |x| x.to_string());
    let mut row: Vec<String> = r.target.iter().map(f64::to_string).collect();
    row.push(r.status.word().into());
    row.push(r.winner.map_or_else(String::new, |s| s.to_string()));
    row.extend([r.error_m, r.error_fraction_of_d, r.gross_error_m].map(cell));
    row.push(r.corrections.to_string());
    match r.final_position {
        Some(x) => row.extend(x.iter().map(f64::to_string)),
        None => row.extend([String::new(), String::new(), String::new()]),
    }
    match r.final_posture.len() {
        0 => row.extend((0..joints).map(|_| String::new())),
        _ => row.extend(r.final_posture.iter().map(f64::to_string)),
    }
    row.push(r.warnings.join("; "));
    row
}

/// One reach for a person.
fn print_reach(r: &reaching::ReachReport, d: f64) {
    let (Some(winner), Some([x, y, z]), Some(error), Some(gross)) =
        (r.winner, r.final_position, r.error_m, r.gross_error_m)
    else {
        println!("not reached: {}", r.status.word().replace('_', " "));
        return;
    };
    if r.status == Status::Unreachable {
        println!("not reached: out of the arm's reach (the error says how near the arm came)");
    }
    let angles: Vec<String> = r.final_posture.iter().map(|a| format!("{a:.4}")).collect();
    println!("winner: neuron {winner}");
    println!("posture (rad): [{}]", angles.join(", "));
    println!("end effector: [{x:.4}, {y:.4}, {z:.4}] m");
    println!(
        "error: {} after {} ({}); after the gross move {} mm",
        format::mm_and_d(error, d),
        format::corrections(r.corrections),
        r.stop.unwrap_or("no correction").replace('_', " "),
        format::num(1000.0 * gross)
    );
}

fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected X,Y,Z (three numbers separated by commas), got {s:?}"
        ));
    }
    let mut p = [0.0; 3];
    for (i, part) in parts.iter().enumerate() {
        let x: f64 = part
            .trim()
            .parse()
            .map_err(|_| format!("{part:?} is not a number"))?;
        if !x.is_finite() {
            return Err(format!("{part:?} is not a finite number"));
        }
        p[i] = x;
    }
    Ok(p)
}
