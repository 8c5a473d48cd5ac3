//! `vmc`: train, use and check visuomotor maps, and run the reproduction suites.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use experiments::config::Config;
use experiments::curves::CurveFormat;
use experiments::output::{write_atomic, write_bytes};
use experiments::reproduce;
use experiments::run;
use experiments::suites::Suite;
use experiments::{diagnose, measure};
use indicatif::{ProgressBar, ProgressStyle};

/// Self-organising visuomotor learning (Martinetz, Ritter & Schulten): train a Kohonen-map
/// controller that teaches a simulated arm to reach what two cameras see.
#[derive(Parser)]
#[command(
    name = "vmc",
    version,
    about,
    long_about = None,
    after_help = "Logs go to stderr; RUST_LOG sets their level (default info; RUST_LOG=debug adds \
                  per-variant results to reproduce, RUST_LOG=warn keeps only warnings). Exit \
                  codes: 0 success, 1 bad input or a failed check (the reason on stderr)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train one map; write DIR/learning_curve.csv and DIR/map.json (and, if asked,
    /// snapshots.json, viewer.html and the run's figures).
    Train {
        /// The setup (a TOML file, e.g. configs/redundant-5dof.toml).
        #[arg(long)]
        config: PathBuf,
        /// The seed of the initial map and of the targets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Trials to run (default: the config's `trials`).
        #[arg(long)]
        trials: Option<u64>,
        /// The output directory.
        #[arg(long, default_value = "target/vmc-train")]
        out: PathBuf,
        /// Also write DIR/diagnostics.csv: every 100 trials, the map's order and how many
        /// neurons' A_s have lost a direction (the run diagnosed against the model as it goes).
        #[arg(long)]
        diagnostics: bool,
        /// Keep the map after these trials (e.g. 0,200,1000,10000; 0 is the initial map, k the
        /// map after k trials; each at most the run's trials, none twice) in
        /// DIR/snapshots.json: per snapshot every neuron's w, the end point of its gross move,
        /// and the postures reached for five fixed targets. The run learns the same with and
        /// without snapshots.
        #[arg(long, value_name = "TRIALS", allow_hyphen_values = true)]
        snapshots: Option<String>,
        /// Draw the run's figures into PLOT_DIR: learning_curve.svg (error and gross error vs
        /// trial), postures.svg (postures along the work-space diagonal, as Fig. 3) and, with
        /// snapshots, fig9_unfolding.svg (the lattice unfolding).
        #[arg(long, value_name = "PLOT_DIR")]
        plot: Option<PathBuf>,
        /// Also write DIR/viewer.html (a self-contained page: the snapshots with a slider, the
        /// arm's postures, the lattice in both cameras, the learning curve). Without
        /// --snapshots it keeps 0, 10, 20, 50, 100, 200, 500, ... and the last trial.
        #[arg(long)]
        view: bool,
    },
    /// Write a self-contained viewer.html of a run written by `vmc train --snapshots` (or
    /// --view): its snapshots with a slider and a play button, the arm's gross and final
    /// postures for five fixed targets (side and top view), the lattice in both camera images
    /// and the learning curve. It needs no network.
    View {
        /// The run directory (map.json, snapshots.json, learning_curve.csv).
        #[arg(long, value_name = "DIR")]
        run: PathBuf,
        /// The page to write (default: DIR/viewer.html).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Reach a target with a trained map (learning off); print the posture and the error.
    Reach {
        /// A map written by `vmc train` (it holds the setup it was trained on).
        #[arg(long)]
        map: PathBuf,
        /// Use this setup instead of the map's own; its arm and cameras must be the map's. Maps
        /// written before maps described themselves need it.
        #[arg(long)]
        config: Option<PathBuf>,
        /// The target, metres: X,Y,Z.
        #[arg(long, value_parser = parse_point, allow_hyphen_values = true, required_unless_present = "targets", conflicts_with = "targets")]
        target: Option<[f64; 3]>,
        /// A CSV file of targets with the header x,y,z (metres): one output row per target
        /// (CSV, or JSON lines with --json).
        #[arg(long)]
        targets: Option<PathBuf>,
        /// Machine-readable output: one JSON object per target (target, winner, gross_posture,
        /// final_posture, final_position, error_m, error_fraction_of_d, gross_error_m,
        /// warnings).
        #[arg(long)]
        json: bool,
    },
    /// Validate a config: exit 0, or print what is wrong and exit 1.
    Check {
        /// The TOML file.
        #[arg(long)]
        config: PathBuf,
        /// Also draw the setup (Fig. 1: the arm in the middle of its initial postures, the
        /// cameras, the work space; side and top view) into DIR/fig1_setup.svg.
        #[arg(long, value_name = "DIR")]
        plot: Option<PathBuf>,
    },
    /// Run the reproduction suites and write CSVs, figures, summary.json and report.md.
    Reproduce {
        /// The output directory.
        #[arg(long, default_value = "target/reproduce")]
        out: PathBuf,
        /// Run seeds 0 .. N.
        #[arg(long, default_value_t = 20)]
        seeds: u64,
        /// Run only this suite (default: all).
        #[arg(long, value_parser = suite_parser())]
        suite: Option<Suite>,
        /// A smoke run: 2 seeds.
        #[arg(long)]
        quick: bool,
        /// The per-trial learning curves (columns variant, seed, trial, error, error_gross):
        /// `parquet` (learning_curve.parquet and learning_curve_robust.parquet, zstd, errors
        /// stored as float32, about 43 MB each for 20 seeds), `csv` (learning_curve.csv and
        /// learning_curve_robust.csv, full f64 precision, about 400 MB each) or `none`.
        #[arg(long, default_value = "parquet", value_parser = ["parquet", "csv", "none"])]
        curves: String,
        /// The directory holding the configs.
        #[arg(long, default_value = "configs")]
        configs: PathBuf,
    },
    /// Diagnose many seeds of a setup: every 100 trials, the map's order and the singular values
    /// of J_v A_s (the true visuomotor Jacobian times the learnt one); write DIR/diagnostics.csv
    /// and DIR/verdicts.md (per seed: converged or not, and why), draw DIR/fig_diagnosis.svg (the
    /// lowest converging and the lowest failing seed) and print the verdicts.
    Diagnose {
        /// The setup (a TOML file).
        #[arg(long)]
        config: PathBuf,
        /// The seeds, A..B (B excluded).
        #[arg(long, value_parser = parse_seeds, default_value = "0..20")]
        seeds: std::ops::Range<u64>,
        /// The output directory.
        #[arg(long, default_value = "target/vmc-diagnose")]
        out: PathBuf,
    },
    /// A long run of one map (nothing kept per trial): log progress every 100 000 trials, then
    /// check that every number of the map is finite and the error of the last 10 000 trials is
    /// below 50% of D; exit 1 otherwise.
    Soak {
        /// The setup (a TOML file).
        #[arg(long, default_value = "configs/redundant-5dof.toml")]
        config: PathBuf,
        /// Trials to run.
        #[arg(long, default_value_t = 1_000_000)]
        trials: u64,
        /// The seed of the initial map and of the targets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

/// The suites by their command-line names (`--help` lists them).
fn suite_parser() -> impl clap::builder::TypedValueParser<Value = Suite> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Suite::ALL.map(Suite::cli_name))
        .map(|name: String| Suite::from_cli_name(&name).expect("one of the possible values"))
}

fn parse_seeds(s: &str) -> Result<std::ops::Range<u64>, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("expected A..B (e.g. 0..50), got {s:?}"))?;
    let num = |x: &str| {
        x.trim()
            .parse::<u64>()
            .map_err(|_| format!("{x:?} is not a seed (a whole number)"))
    };
    let (a, b) = (num(a)?, num(b)?);
    if a >= b {
        return Err(format!("{s:?} holds no seed: A must be below B"));
    }
    Ok(a..b)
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

fn bar(total: u64) -> ProgressBar {
    let pb = ProgressBar::new(total);
    pb.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} trials ({eta} left)",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    match run_cli(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_cli(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Check { config, plot } => match Config::load(&config) {
            Ok(setup) => {
                println!(
                    "{}: ok ({} joints, lattice {:?}, {} trials)",
                    config.display(),
                    setup.arm.joint_count(),
                    setup.lattice.shape(),
                    setup.config.trials
                );
                if let Some(dir) = plot {
                    std::fs::create_dir_all(&dir)
                        .with_context(|| format!("cannot create {}", dir.display()))?;
                    let posture = experiments::suites::redundancy::middle_posture(&setup);
                    let svg = experiments::suites::redundancy::setup_view(&setup, &posture)
                        .context("cannot draw the setup")?;
                    let file = dir.join("fig1_setup.svg");
                    write_bytes(&file, svg.as_bytes())?;
                    println!("wrote {}", file.display());
                }
                Ok(ExitCode::SUCCESS)
            }
            Err(e) => {
                eprintln!("{:#}", anyhow::Error::from(e));
                Ok(ExitCode::FAILURE)
            }
        },
        Command::Train {
            config,
            seed,
            trials,
            out,
            diagnostics,
            snapshots,
            plot,
            view,
        } => {
            let setup = Config::load(&config)?;
            let trials = trials.unwrap_or(setup.config.trials);
            let _span = tracing::info_span!("train", seed).entered();
            tracing::info!(
                config = %config.display(),
                name = %setup.config.name,
                joints = setup.arm.joint_count(),
                lattice = ?setup.lattice.shape(),
                trials,
                remedies = setup.config.learning.remedies.is_some(),
                "config resolved"
            );
            let started = std::time::Instant::now();
            // The config's own bound: train keeps two numbers per trial in memory.
            let max = experiments::config::MAX_TRIALS;
            anyhow::ensure!(
                (1..=max).contains(&trials),
                "--trials must be 1 ..= {max}, got {trials} (longer runs: vmc soak)"
            );
            let at = match snapshots {
                Some(list) => Some(experiments::snapshots::parse(&list, trials)?),
                None => view.then(|| experiments::snapshots::default_trials(trials)),
            };
            std::fs::create_dir_all(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            let pb = bar(trials);
            let params = setup.config.learning.clone();
            let progress = |k| pb.inc(k);
            // Snapshots are taken by the run's observer: the run is the same without them.
            let mut recorder = at.map(|at| experiments::snapshots::Recorder::new(&setup, at));
            let mut snap = |step: &run::Step<'_>| {
                if let Some(r) = &mut recorder {
                    r.observe(step);
                }
            };
            // With --diagnostics the one run is diagnosed as it goes.
            let (trace, r) = if diagnostics {
                let (trace, r) =
                    diagnose::trace_observed(&setup, params, seed, trials, &progress, snap)?;
                (Some(trace), r)
            } else {
                let r = run::train_observed(&setup, params, seed, trials, &progress, |s, _, _| {
                    snap(s)
                })?;
                (None, r)
            };
            let snapshots = recorder.map(|rec| rec.finish(&r));
            pb.finish_and_clear();
            tracing::info!(seconds = started.elapsed().as_secs_f64(), "trained");
            // Streamed, as reproduce writes its curves: a long run is never held as text.
            write_atomic(&out.join("learning_curve.csv"), |w| {
                experiments::output::write_learning_curve(w, &r.errors, &r.errors_gross)
            })?;
            let last = measure::final_error(&r.errors);
            println!(
                "trained {trials} trials (seed {seed}): mean error of the last 100 trials {:.3}% of D; wrote {}",
                100.0 * last,
                out.display()
            );
            // The verdict travels with the map, so that `vmc reach` can warn its users.
            let file = experiments::reach::map_file(
                &setup,
                &r,
                &experiments::reach::vmc_trainer(&experiments::reproduce::commit()),
            )?;
            match &file.verdict {
                Some(v) if v.converged => println!(
                    "converged: the final error is at most {:.0}% of D",
                    100.0 * v.level
                ),
                Some(v) => tracing::warn!(
                    "not converged: the final error {:.3}% of D is above {:.0}%; {}",
                    100.0 * v.final_error,
                    100.0 * v.level,
                    v.cause.as_deref().unwrap_or("no diagnosis")
                ),
                None => tracing::warn!(
                    "not converged: the final error is not a number (no target seen in the last trials)"
                ),
            }
            write_bytes(&out.join("map.json"), file.to_json().as_bytes())?;
            if let Some(trace) = trace {
                write_atomic(&out.join("diagnostics.csv"), |w| {
                    diagnose::write_csv(w, trace.iter().map(|d| (seed, d)))
                })?;
            }
            if let Some(file) = &snapshots {
                let path = out.join(experiments::snapshots::FILE);
                write_bytes(&path, serde_json::to_string(file)?.as_bytes())?;
                println!(
                    "wrote {} ({} snapshots)",
                    path.display(),
                    file.snapshots.len()
                );
            }
            if let Some(dir) = plot {
                for f in experiments::plots::write(&dir, &setup, &r, snapshots.as_ref())? {
                    println!("wrote {}", f.display());
                }
            }
            if view {
                let file = snapshots.as_ref().expect("--view takes snapshots");
                let html = experiments::viewer::html(&setup, file, &r.errors, &r.errors_gross)?;
                let path = out.join(experiments::viewer::FILE);
                write_bytes(&path, html.as_bytes())?;
                println!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Reach {
            map,
            config,
            target,
            targets,
            json,
        } => {
            let _span = tracing::info_span!("reach").entered();
            let loaded = experiments::reach::load(&map, config.as_deref())?;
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
                (Some(file), _) => experiments::reach::read_targets(file)?,
                (None, Some(t)) => vec![t],
                (None, None) => anyhow::bail!("give --target X,Y,Z or --targets FILE.csv"),
            };
            let d = loaded.setup.config.work_space.linear_dimension();
            let mut csv =
                (targets.is_some() && !json).then(|| csv::Writer::from_writer(std::io::stdout()));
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
                let r = experiments::reach::reach(&loaded, p)?;
                if json {
                    println!("{}", serde_json::to_string(&r)?);
                } else if let Some(w) = &mut csv {
                    let mut row: Vec<String> = r.target.iter().map(f64::to_string).collect();
                    row.push(r.winner.to_string());
                    row.extend(
                        [r.error_m, r.error_fraction_of_d, r.gross_error_m].map(|x| x.to_string()),
                    );
                    row.extend(r.final_position.iter().map(f64::to_string));
                    row.extend(r.final_posture.iter().map(f64::to_string));
                    row.push(r.warnings.join("; "));
                    w.write_record(&row)?;
                } else {
                    for w in &r.warnings {
                        tracing::warn!("{w}");
                    }
                    let angles: Vec<String> =
                        r.final_posture.iter().map(|a| format!("{a:.4}")).collect();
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
        Command::Soak {
            config,
            trials,
            seed,
        } => soak(&config, trials, seed),
        Command::View { run, out } => {
            let html = experiments::viewer::of_run_dir(&run)?;
            let path = out.unwrap_or_else(|| run.join(experiments::viewer::FILE));
            write_bytes(&path, html.as_bytes())?;
            println!("wrote {}", path.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Diagnose { config, seeds, out } => {
            let setup = Config::load(&config)?;
            std::fs::create_dir_all(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            let seeds: Vec<u64> = seeds.collect();
            let verdicts = diagnose::study(&setup, &seeds)?;
            write_atomic(&out.join("diagnostics.csv"), |w| {
                diagnose::write_study_csv(w, &verdicts)
            })?;
            let table = diagnose::verdict_table(&verdicts);
            write_bytes(&out.join("verdicts.md"), table.as_bytes())?;
            if let Some(svg) = diagnose::figure(&verdicts) {
                write_bytes(&out.join("fig_diagnosis.svg"), svg?.as_bytes())?;
            }
            println!("{table}");
            println!("wrote {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Reproduce {
            out,
            seeds,
            suite,
            quick,
            curves,
            configs,
        } => {
            let opts = reproduce::Options {
                curves: match curves.as_str() {
                    "parquet" => Some(CurveFormat::Parquet),
                    "csv" => Some(CurveFormat::Csv),
                    _ => None,
                },
                out,
                configs,
                seeds: if quick { 2 } else { seeds },
                suites: suite.map_or_else(|| Suite::ALL.to_vec(), |s| vec![s]),
            };
            let pb = bar(0);
            let summary = reproduce::reproduce(&opts, &|n| pb.set_length(n), &|k| pb.inc(k))?;
            pb.finish_and_clear();
            println!(
                "{:<5} {:>10}  {:<18} {:<27} robust recipe",
                "claim", "threshold", "", "paper's rule"
            );
            for c in &summary.claims {
                let twin = summary.claims_robust.iter().find(|r| r.id == c.id);
                println!(
                    "{:<5} {:>2} {:<8} {}   {}",
                    c.id,
                    c.direction.symbol(),
                    c.threshold,
                    verdict_words(c, summary.judged),
                    twin.map_or_else(|| "not run".into(), |t| verdict_words(t, summary.judged)),
                );
            }
            if !summary.judged {
                println!(
                    "a smoke run: {} seeds are too few to judge (at least {}); verdicts in parentheses are not judged",
                    summary.seeds,
                    experiments::report::JUDGED_FROM
                );
            }
            println!("wrote {}", opts.out.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// A claim's median (or share, or worst seed), seeds passing and verdict, for the terminal.
fn verdict_words(c: &experiments::claims::Claim, judged: bool) -> String {
    let passing = c
        .seeds_passing
        .map_or_else(|| "all seeds".into(), |n| format!("{n}/{}", c.seeds));
    let verdict = match (judged, c.pass) {
        (true, true) => "pass",
        (true, false) => "FAIL",
        (false, true) => "(pass)",
        (false, false) => "(fail)",
    };
    format!("{:>10.5} {:<8} {:<6}", c.measured, passing, verdict)
}

/// The window of the soak's final error check, trials.
const SOAK_WINDOW: usize = 10_000;
/// The soak passes when the mean error of its last window is below this fraction of D.
const SOAK_MAX_ERROR: f64 = 0.5;
/// Progress is logged every this many trials.
const SOAK_LOG_EVERY: u64 = 100_000;

/// `vmc soak`: one map, `trials` trials, O(1) memory.
fn soak(config: &std::path::Path, trials: u64, seed: u64) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(trials > 0, "--trials must be at least 1");
    let setup = Config::load(config)?;
    let (mut init_rng, mut target_rng) = run::rngs(seed);
    let params = run::seeded(setup.config.learning.clone(), seed);
    let mut net = run::initial_network(&setup, params, &mut init_rng)?;
    // The last SOAK_WINDOW errors (fraction of D), NaN where the target was unseen (a ring).
    let mut window = vec![f64::NAN; SOAK_WINDOW.min(trials as usize)];
    let mut non_finite_errors = 0u64;
    let started = std::time::Instant::now();
    let window_mean = |w: &[f64]| measure::mean_over(w, 0, w.len());
    run::drive(&setup, &mut net, &mut target_rng, trials, |step| {
        if step.target_seen && !step.error.is_finite() {
            non_finite_errors += 1;
        }
        let len = window.len();
        window[(step.t as usize) % len] = step.error;
        if (step.t + 1) % SOAK_LOG_EVERY == 0 {
            tracing::info!(
                trial = step.t + 1,
                error_last_10k = format_args!("{:.4}% of D", 100.0 * window_mean(&window)),
                finite = step.net.is_finite(),
                elapsed_s = format_args!("{:.1}", started.elapsed().as_secs_f64()),
                "soak"
            );
        }
    });
    let elapsed = started.elapsed().as_secs_f64();
    let st = *net.stats();
    let mean = window_mean(&window);
    let finite = net.is_finite();
    println!(
        "soak: {trials} trials of {} (seed {seed}) in {elapsed:.1} s",
        config.display()
    );
    println!(
        "mean error of the last {} trials: {:.4}% of D (bound {:.0}%)",
        window.len(),
        100.0 * mean,
        100.0 * SOAK_MAX_ERROR
    );
    println!(
        "skipped: {} unseen targets, {} unseen gross moves, {} unseen fine moves; \
         eq. (3) skipped {} times, eq. (6) {} times",
        st.unseen_target,
        st.unseen_gross,
        st.unseen_fine,
        st.a_updates_skipped,
        st.theta_updates_skipped
    );
    println!("every number of the map finite: {finite}");
    if finite && non_finite_errors == 0 && mean < SOAK_MAX_ERROR {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "soak failed: map finite {finite}, NaN errors {non_finite_errors}, \
             final error {:.4} of D (must be < {SOAK_MAX_ERROR})",
            mean
        );
        Ok(ExitCode::FAILURE)
    }
}
