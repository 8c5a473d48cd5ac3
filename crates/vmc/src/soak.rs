//! `vmc soak`: one map trained for a long time, nothing kept per trial, checked at the end.

use std::convert::Infallible;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;

use runs::config::Config;
use runs::{measure, training};

/// `vmc soak`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The setup (a TOML file).
    #[arg(long, default_value = "configs/redundant-5dof.toml")]
    pub config: PathBuf,
    /// Trials to run.
    #[arg(long, default_value_t = 1_000_000)]
    pub trials: u64,
    /// The seed of the initial map and of the targets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Runs the soak; exit 1 when a number went non-finite or the error is too large.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    soak(&args.config, args.trials, args.seed)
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
    let (mut init_rng, mut target_rng) = training::rngs(seed);
    let params = training::seeded(setup.config.learning.clone(), seed);
    let mut net = training::initial_network(&setup, params, &mut init_rng)?;
    // The last SOAK_WINDOW errors (fraction of D), NaN where the target was unseen (a ring).
    let mut window = vec![f64::NAN; SOAK_WINDOW.min(trials as usize)];
    let mut non_finite_errors = 0u64;
    let started = std::time::Instant::now();
    let window_mean = |w: &[f64]| measure::mean_over(w, 0, w.len());
    training::drive(&setup, &mut net, (&mut target_rng, seed), trials, |step| {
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
        ControlFlow::<Infallible>::Continue(())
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
