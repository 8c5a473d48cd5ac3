//! `vmc reach`: targets reached with a trained map, learning off.

use std::path::PathBuf;
use std::process::ExitCode;

/// `vmc reach`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// A map written by `vmc train` (it holds the setup it was trained on).
    #[arg(long)]
    pub map: PathBuf,
    /// Use this setup instead of the map's own; its arm and cameras must be the map's. Maps
    /// written before maps described themselves need it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The target, metres: X,Y,Z.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true, required_unless_present = "targets", conflicts_with = "targets")]
    pub target: Option<[f64; 3]>,
    /// A CSV file of targets with the header x,y,z (metres): one output row per target
    /// (CSV, or JSON lines with --json).
    #[arg(long)]
    pub targets: Option<PathBuf>,
    /// Machine-readable output: one JSON object per target (target, winner, gross_posture,
    /// final_posture, final_position, error_m, error_fraction_of_d, gross_error_m,
    /// warnings).
    #[arg(long)]
    pub json: bool,
}

/// Reaches every target; one line (or row) per target.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Args {
        map,
        config,
        target,
        targets,
        json,
    } = args;
    let _span = tracing::info_span!("reach").entered();
    let loaded = runs::maps::load(&map, config.as_deref())?;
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
    let points = match (&targets, target) {
        (Some(file), _) => runs::maps::read_targets(file)?,
        (None, Some(t)) => vec![t],
        (None, None) => anyhow::bail!("give --target X,Y,Z or --targets FILE.csv"),
    };
    let d = loaded.setup.config.work_space.linear_dimension();
    let mut csv = (targets.is_some() && !json).then(|| csv::Writer::from_writer(std::io::stdout()));
    if let Some(w) = &mut csv {
        let mut header: Vec<String> = [
            "x",
            "y",
            "z",
            "winner",
            "error_m",
            "error_fraction_of_d",
            "gross_error_m",
        ]
        .map(String::from)
        .to_vec();
        header.extend(["final_x", "final_y", "final_z"].map(String::from));
        header.extend((0..loaded.network.joints()).map(|j| format!("theta_{j}")));
        header.push("warnings".into());
        w.write_record(&header)?;
    }
    for p in points {
        let r = runs::maps::reach(&loaded, p)?;
        if json {
            println!("{}", serde_json::to_string(&r)?);
        } else if let Some(w) = &mut csv {
            let mut row: Vec<String> = r.target.iter().map(f64::to_string).collect();
            row.push(r.winner.to_string());
            row.extend([r.error_m, r.error_fraction_of_d, r.gross_error_m].map(|x| x.to_string()));
            row.extend(r.final_position.iter().map(f64::to_string));
            row.extend(r.final_posture.iter().map(f64::to_string));
            row.push(r.warnings.join("; "));
            w.write_record(&row)?;
        } else {
            for w in &r.warnings {
                tracing::warn!("{w}");
            }
            let angles: Vec<String> = r.final_posture.iter().map(|a| format!("{a:.4}")).collect();
            println!("winner: neuron {}", r.winner);
            println!("posture (rad): [{}]", angles.join(", "));
            let [x, y, z] = r.final_position;
            println!("end effector: [{x:.4}, {y:.4}, {z:.4}] m");
            println!(
                "error: {:.4} mm ({:.3}% of D = {d} m); after the gross move {:.4} mm",
                1000.0 * r.error_m,
                100.0 * r.error_fraction_of_d,
                1000.0 * r.gross_error_m
            );
        }
    }
    if let Some(mut w) = csv {
        w.flush()?;
    }
    Ok(ExitCode::SUCCESS)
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
