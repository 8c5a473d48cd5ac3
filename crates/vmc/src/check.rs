//! `vmc check`: a config validated, and its setup drawn if asked.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use runs::config::Config;
use runs::files::write_bytes;

/// `vmc check`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The TOML file.
    #[arg(long)]
    pub config: PathBuf,
    /// Also draw the setup (Fig. 1: the arm in the middle of its initial postures, the
    /// cameras, the work space; side and top view) into DIR/fig1_setup.svg.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

/// Validates the config: exit 0, or the error on stderr and exit 1.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Args { config, plot } = args;
    let setup = match Config::load(&config) {
        Ok(setup) => setup,
        Err(e) => {
            eprintln!("{:#}", anyhow::Error::from(e));
            return Ok(ExitCode::FAILURE);
        }
    };
    println!(
        "{}: ok ({} joints, lattice {:?}, {} trials)",
        config.display(),
        setup.arm.joint_count(),
        setup.lattice.shape(),
        setup.config.trials
    );
    if let kinematics::PostureSampler::Home(h) = &setup.postures {
        let angles: Vec<String> = h.home.iter().map(|a| format!("{a:.4}")).collect();
        let c = setup.config.work_space.centre();
        println!(
            "initial postures: within {} rad of home [{}] ({})",
            h.spread,
            angles.join(", "),
            if setup.config.postures.home.is_some() {
                "as given".to_owned()
            } else {
                format!(
                    "computed: the tip at the work space's centre [{:.4}, {:.4}, {:.4}] m; put it \
                     in [postures] home to keep it",
                    c.x, c.y, c.z
                )
            }
        );
    }
    if let Some(dir) = plot {
        runs::files::create_dir(&dir)?;
        let posture = runs::plots::middle_posture(&setup);
        let svg = runs::plots::setup_view(&setup, &posture).context("cannot draw the setup")?;
        let file = dir.join("fig1_setup.svg");
        write_bytes(&file, svg.as_bytes())?;
        println!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}
