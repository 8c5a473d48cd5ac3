//! `vmc train`: one map trained and written into a directory, with a verdict.

use std::convert::Infallible;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use runs::config::{Config, Setup};
use runs::job::{self, Extras, Keep, Trained};
use runs::{format, measure, snapshots, test_protocol};

/// `vmc train`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The setup (a TOML file, e.g. configs/redundant-5dof.toml).
    #[arg(long)]
    pub config: PathBuf,
    /// The seed of the initial map and of the targets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Trials to run (default: the config's `trials`).
    #[arg(long)]
    pub trials: Option<u64>,
    /// The output directory.
    #[arg(long, default_value = "target/vmc-train")]
    pub out: PathBuf,
    /// Also write DIR/diagnostics.csv: every 100 trials, the map's order and how many
    /// neurons' A_s have lost a direction (the run diagnosed against the model as it goes).
    #[arg(long)]
    pub diagnostics: bool,
    /// Keep the map after these trials (e.g. 0,200,1000,10000; 0 is the initial map, k the
    /// map after k trials; each at most the run's trials, none twice) in
    /// DIR/snapshots.json: per snapshot every neuron's w, the end point of its gross move,
    /// and the postures reached for five fixed targets. The run learns the same with and
    /// without snapshots.
    #[arg(long, value_name = "TRIALS", allow_hyphen_values = true)]
    pub snapshots: Option<String>,
    /// Draw the run's figures into PLOT_DIR: learning_curve.svg (error and gross error vs
    /// trial), postures.svg (postures along the work-space diagonal, as Fig. 3) and, with
    /// snapshots, fig9_unfolding.svg (the lattice unfolding).
    #[arg(long, value_name = "PLOT_DIR")]
    pub plot: Option<PathBuf>,
    /// Do not test the map: by default it is tested, learning off, on 500 held-out targets
    /// after 0, 100, 200, 500, 1000, 2000, 5000, ... trials and at the end, after the gross move
    /// and after 1, 2 and 3 corrections (DIR/test_error.csv), and its verdict is judged on that.
    #[arg(long)]
    pub no_test: bool,
    /// Also write DIR/viewer.html (a self-contained page: the snapshots with a slider, the
    /// arm's postures, the lattice in both cameras, the learning curve). Without
    /// --snapshots it keeps 0, 10, 20, 50, 100, 200, 500, ... and the last trial.
    #[arg(long)]
    pub view: bool,
}

/// Trains, writes the run, prints where and whether the map converged.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let setup = Config::load(&args.config)?;
    let (seed, out) = (args.seed, &args.out);
    let trials = args.trials.unwrap_or(setup.config.trials);
    let _span = tracing::info_span!("train", seed).entered();
    log_config(&args, &setup, trials);
    let started = std::time::Instant::now();
    // The config's own bound: train keeps two numbers per trial in memory.
    let max = runs::config::MAX_TRIALS;
    anyhow::ensure!(
        (1..=max).contains(&trials),
        "--trials must be 1 ..= {max}, got {trials} (longer runs: vmc soak)"
    );
    let keep = what_to_keep(&args, trials)?;
    let trained = train_with_progress(&setup, seed, trials, &keep)?;
    tracing::info!(seconds = started.elapsed().as_secs_f64(), "trained");
    let extras = Extras {
        plot: args.plot.clone(),
        view: args.view,
    };
    let written = job::write(out, &setup, &trained, &extras)?;
    print_errors(&setup, &trained, (seed, trials), out);
    report_verdict(trained.map.verdict.as_ref());
    print_written(out, &trained, &written);
    Ok(ExitCode::SUCCESS)
}

/// Logs the setup the config resolved to, before the run starts.
fn log_config(args: &Args, setup: &Setup, trials: u64) {
    tracing::info!(
        config = %args.config.display(),
        name = %setup.config.name,
        joints = setup.arm.joint_count(),
        lattice = ?setup.lattice.shape(),
        trials,
        remedies = setup.config.learning.remedies.is_some(),
        "config resolved"
    );
}

/// What the run keeps besides the map: diagnostics, snapshots (those `--view` needs when none
/// are asked for) and, unless `--no-test`, the test curve.
fn what_to_keep(args: &Args, trials: u64) -> anyhow::Result<Keep> {
    Ok(Keep {
        diagnostics: args.diagnostics,
        snapshots: match &args.snapshots {
            Some(list) => Some(snapshots::parse(list, trials)?),
            None => args.view.then(|| snapshots::default_trials(trials)),
        },
        test: (!args.no_test).then(|| test_protocol::Plan::default_for(trials)),
    })
}

/// The run, trained with a progress bar that is cleared at the end.
fn train_with_progress(
    setup: &Setup,
    seed: u64,
    trials: u64,
    keep: &Keep,
) -> anyhow::Result<Trained> {
    let pb = crate::progress::trials(trials);
    let trainer = runs::maps::vmc_trainer(&runs::maps::commit());
    let mut last = 0;
    let flow = job::train(
        setup,
        seed,
        trials,
        keep,
        &trainer,
        runs::training::PROGRESS_EVERY,
        |done| {
            pb.inc(done - last);
            last = done;
            ControlFlow::<Infallible>::Continue(())
        },
    )?;
    let ControlFlow::Continue(trained) = flow;
    pb.finish_and_clear();
    Ok(trained)
}

/// Prints where the run went, its training error and, if tested, its last test error.
fn print_errors(setup: &Setup, trained: &Trained, (seed, trials): (u64, u64), out: &Path) {
    let d = setup.config.work_space.linear_dimension();
    let final_error = measure::final_error(&trained.run.errors);
    println!(
        "trained {trials} trials (seed {seed}); wrote {}",
        out.display()
    );
    println!(
        "training error (the mean of the last 100 trials{}): {}",
        if setup.config.learning.remedies.is_some() {
            ", exploration noise included"
        } else {
            ""
        },
        format::mm_and_d(final_error * d, d)
    );
    if let Some(c) = trained.test.as_ref().and_then(|t| t.last()) {
        let k = c.by_k.len() - 1;
        println!(
            "test error ({} held-out targets, learning off), median: {} after one correction, {} after {k}",
            test_protocol::TARGETS,
            format::mm_and_d(c.at(1).median_m, d),
            format::mm_and_d(c.at(k).median_m, d),
        );
    }
}

/// Says whether the map converged: printed if it did, a warning if not.
fn report_verdict(verdict: Option<&visuomotor::Verdict>) {
    // The verdict travels with the map, so that `vmc reach` can warn its users.
    match verdict {
        Some(v) if v.converged => println!(
            "converged: the {} is at most {}",
            v.measured_as.as_deref().unwrap_or("final error"),
            level(v)
        ),
        Some(v) => tracing::warn!(
            "not converged: the {} is {}% of D, above {}; {}",
            v.measured_as.as_deref().unwrap_or("final error"),
            format::num(100.0 * v.final_error),
            level(v),
            v.cause.as_deref().unwrap_or("no diagnosis")
        ),
        None => {
            tracing::warn!("not converged: the error is not a number (no target seen at the end)")
        }
    }
}

/// The level a verdict judged against, in words: 1% of D, or for cameras of pixels 1.5 x their
/// limit where that is higher.
fn level(v: &visuomotor::Verdict) -> String {
    if v.level > runs::measure::LEVEL {
        format!(
            "{}% of D (1.5 x the cameras' limit after one step)",
            format::num(100.0 * v.level)
        )
    } else {
        format!("{} of D", format::level())
    }
}

/// Prints what was kept and asked for (the curve and the map are in the first line).
fn print_written(out: &Path, trained: &Trained, written: &[PathBuf]) {
    for path in &written[2..] {
        match &trained.snapshots {
            Some(file) if path == &out.join(snapshots::FILE) => println!(
                "wrote {} ({} snapshots)",
                path.display(),
                file.snapshots.len()
            ),
            _ => println!("wrote {}", path.display()),
        }
    }
}
