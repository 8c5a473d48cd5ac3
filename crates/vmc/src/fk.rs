//! `vmc fk`: where a posture puts the tip, and whether each camera sees it (for choosing a home
//! posture without writing forward kinematics).

use std::path::PathBuf;
use std::process::ExitCode;

use runs::config::Config;
use serde::Serialize;

/// `vmc fk`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The setup (a TOML file).
    #[arg(long)]
    pub config: PathBuf,
    /// The joint angles, radians: A,B,C,... (one per joint; default: the setup's home posture,
    /// or the middle of its convex postures).
    #[arg(long, value_name = "A,B,C,...", allow_hyphen_values = true)]
    pub posture: Option<String>,
    /// Machine-readable output: one JSON object (posture, tip, within_limits, in_work_space,
    /// cameras: [{name, sees, image, why_not}]).
    #[arg(long)]
    pub json: bool,
}

/// What a camera makes of the tip.
#[derive(Serialize)]
struct Seen {
    name: &'static str,
    sees: bool,
    image: Option<[f64; 2]>,
    why_not: Option<String>,
}

#[derive(Serialize)]
struct Fk {
    posture: Vec<f64>,
    tip: [f64; 3],
    within_limits: bool,
    in_work_space: bool,
    cameras: [Seen; 2],
}

/// Prints the tip and what the cameras see of it.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let setup = Config::load(&args.config)?;
    let n = setup.arm.joint_count();
    let posture = match &args.posture {
        Some(list) => parse_posture(list, n)?,
        None => runs::plots::middle_posture(&setup),
    };
    let tip = setup.arm.end_effector(&posture);
    let ws = &setup.config.work_space;
    let see = |name, camera: &stereo_vision::Camera| match camera.project(tip) {
        Ok(p) => Seen {
            name,
            sees: true,
            image: Some([p.x, p.y]),
            why_not: None,
        },
        Err(e) => Seen {
            name,
            sees: false,
            image: None,
            why_not: Some(e.to_string()),
        },
    };
    let fk = Fk {
        within_limits: setup.arm.within_limits(&posture),
        in_work_space: tip.cmpge(ws.min_corner()).all() && tip.cmple(ws.max_corner()).all(),
        cameras: [
            see("camera 1 (left)", &setup.eyes.left),
            see("camera 2 (right)", &setup.eyes.right),
        ],
        tip: tip.to_array(),
        posture,
    };
    if args.json {
        println!("{}", serde_json::to_string(&fk)?);
        return Ok(ExitCode::SUCCESS);
    }
    let [x, y, z] = fk.tip;
    println!("tip: [{x:.4}, {y:.4}, {z:.4}] m");
    println!(
        "within the joint limits: {}; inside the work space: {}",
        yes(fk.within_limits),
        yes(fk.in_work_space)
    );
    for c in &fk.cameras {
        match (&c.image, &c.why_not) {
            (Some([u, v]), _) => println!("{} sees it at ({u:.4}, {v:.4})", c.name),
            (None, why) => println!(
                "{} does not see it: {}",
                c.name,
                why.as_deref().unwrap_or("unseen")
            ),
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// `n` comma-separated finite angles.
fn parse_posture(list: &str, n: usize) -> anyhow::Result<Vec<f64>> {
    let angles: Vec<f64> = list
        .split(',')
        .map(|a| {
            a.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| anyhow::anyhow!("--posture: {a:?} is not a finite angle (radians)"))
        })
        .collect::<Result<_, _>>()?;
    anyhow::ensure!(
        angles.len() == n,
        "--posture: the arm has {n} joints, got {} angles",
        angles.len()
    );
    Ok(angles)
}
