//! ReachTrace targets with a trained map, learning off: the gross move, then up to `K` visual
//! corrections with the winner's `A_s` ([`visuomotor::Network::reach_corrected`]), each undone
//! when it does not bring what the cameras see closer to the target. A batch gives one
//! [`ReachReport`] per target, always, in order: a target the cameras cannot see is a row with its
//! status, never an error that stops the batch.

use glam::DVec3;
use nalgebra::Matrix3x4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use simulated_world::{Eyes, SimWorld};
use world::{Corrections, ReachTrace, Stop};

use crate::Error;
use crate::format::{metres, num};
use crate::maps::Map;
use crate::setup_world::Sim;
use crate::test_protocol::infallible_world;
use crate::traced::Traced;

/// Corrections a reach makes by default: with three the median test error of a trained map of
/// the paper's setup falls from about 0.2% of D (one correction, the paper's reach) to about
/// 0.001%; more rarely help (`docs/reproduction/README.md`, the corrections table).
pub const DEFAULT_CORRECTIONS: usize = 3;

/// The most corrections a reach may be asked for.
pub const MAX_CORRECTIONS: usize = 100;

/// How a reach corrects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachOptions {
    /// At most this many corrections after the gross move (1: the paper's reach).
    pub corrections: usize,
    /// Stop correcting once the cameras see the end effector within the retinal distance that
    /// this many metres at the target make in the cameras' least sensitive direction
    /// (`retinal_tolerance`): to first order, the end effector is then within it of the
    /// target.
    pub until_m: Option<f64>,
}

impl Default for ReachOptions {
    fn default() -> Self {
        ReachOptions {
            corrections: DEFAULT_CORRECTIONS,
            until_m: None,
        }
    }
}

impl ReachOptions {
    /// Checks the options: corrections at most [`MAX_CORRECTIONS`], a tolerance finite and
    /// positive. An error names the option.
    pub fn validate(&self) -> Result<(), Error> {
        if self.corrections > MAX_CORRECTIONS {
            return Err(Error::Options(format!(
                "corrections: expected 0 ..= {MAX_CORRECTIONS}, got {}",
                self.corrections
            )));
        }
        if let Some(m) = self.until_m
            && !(m.is_finite() && m > 0.0)
        {
            return Err(Error::Options(format!(
                "until: expected a finite tolerance above 0 mm, got {} mm",
                1000.0 * m
            )));
        }
        Ok(())
    }
}

/// What became of a target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The arm reached for it (how well: the errors).
    Reached,
    /// The cameras cannot see the target: the arm did not move.
    TargetUnseen,
    /// The cameras lost the end effector after the gross move: no correction could be made.
    Lost,
    /// The arm reached for it as its map says, but no posture within the joint limits gets
    /// there ([`kinematics::Arm::certainly_unreachable`]): the error says how near it came.
    /// Written `out_of_reach`.
    #[serde(rename = "out_of_reach")]
    Unreachable,
}

impl Status {
    /// Whether the arm reached the target as well as its map can: neither unseen, lost nor out
    /// of reach.
    pub fn reached(self) -> bool {
        self == Status::Reached
    }

    /// The status as `vmc reach` and Python write it.
    pub fn word(self) -> &'static str {
        match self {
            Status::Reached => "reached",
            Status::TargetUnseen => "target_unseen",
            Status::Lost => "lost",
            Status::Unreachable => "out_of_reach",
        }
    }
}

/// One reach, as `vmc reach --json` writes it (metres and radians; `null` where a number does
/// not exist, e.g. the error of a target the cameras cannot see).
#[derive(Clone, Debug, Serialize)]
pub struct ReachReport {
    /// The target, metres.
    pub target: [f64; 3],
    /// What became of it.
    pub status: Status,
    /// The winning neuron (none when the target is unseen).
    pub winner: Option<usize>,
    /// The posture of the gross move (`theta_s`), radians.
    pub gross_posture: Vec<f64>,
    /// The posture the arm ends in, radians.
    pub final_posture: Vec<f64>,
    /// Where the end effector ends, metres.
    pub final_position: Option<[f64; 3]>,
    /// `|x_f - target|`, metres.
    pub error_m: Option<f64>,
    /// The same as a fraction of the work space's longest edge `D`.
    pub error_fraction_of_d: Option<f64>,
    /// The error after the gross move, metres.
    pub gross_error_m: Option<f64>,
    /// The corrections the final posture holds (after any undone one).
    pub corrections: usize,
    /// Why the corrections stopped: `done` (all allowed were made), `tolerance`, `no_progress`
    /// (the last one did not help and was undone) or `lost` (the cameras lost the end effector;
    /// undone).
    pub stop: Option<&'static str>,
    /// The error after every step executed, metres: the gross move, then each correction
    /// (an undone one included, last).
    pub errors_m: Vec<f64>,
    /// What the user should know: the map did not converge, the target is outside the trained
    /// work space, below the table, out of the arm's reach, unseen.
    pub warnings: Vec<String>,
}

/// Warnings about a target: below the table, outside the trained work space, out of the arm's
/// reach (proven: [`kinematics::Arm::certainly_unreachable`]).
pub(crate) fn target_warnings(map: &Map, x: DVec3) -> Vec<String> {
    let ws = &map.setup.config.work_space;
    let mut w = Vec::new();
    if x.z < 0.0 {
        w.push(format!(
            "the target is below the table (z = {})",
            metres(x.z)
        ));
    }
    let inside = (0..3).all(|i| ws.min[i] <= x[i] && x[i] <= ws.max[i]);
    if !inside {
        let corner = |c: [f64; 3]| format!("[{}, {}, {}]", num(c[0]), num(c[1]), num(c[2]));
        w.push(format!(
            "the target is outside the work space the map was trained on ({} .. {} m): the map \
             extrapolates",
            corner(ws.min),
            corner(ws.max)
        ));
    }
    if map.setup.arm.certainly_unreachable(x) {
        let sphere = &map.reachable;
        w.push(format!(
            "the target is out of the arm's reach: {} from the pivot at [{}, {}, {}] m, which no \
             posture within the joint limits reaches beyond {}",
            metres(x.distance(sphere.centre)),
            num(sphere.centre.x),
            num(sphere.centre.y),
            num(sphere.centre.z),
            metres(sphere.radius)
        ));
    }
    w
}

/// The distance, in the coordinates `map` sees images in (whitened if it whitens), that `m`
/// metres at `x` make in the cameras' least sensitive direction: the smallest singular value of
/// `du/dx` (central differences) times `m`. `None` when the cameras do not see around `x`.
pub(crate) fn retinal_tolerance(map: &Map, x: DVec3, m: f64) -> Option<f64> {
    const STEP: f64 = 1e-6;
    let see = |p: DVec3| map.setup.eyes.see(p).map(|u| map.network.as_seen(&u));
    let mut j = Matrix3x4::zeros();
    for (axis, e) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
        let (p, q) = (see(x + STEP * e)?, see(x - STEP * e)?);
        for k in 0..4 {
            j[(axis, k)] = (p[k] - q[k]) / (2.0 * STEP);
        }
    }
    let smallest = j.singular_values().min();
    Some(m * smallest)
}

/// Reaches targets with one map in its setup's simulated world, one after another (the
/// buffers reused from reach to reach).
pub struct Reacher<'m> {
    map: &'m Map,
    world: Traced<Sim<ChaCha8Rng>>,
    out: ReachTrace,
}

impl<'m> Reacher<'m> {
    /// A reacher for `map`, in the world of its setup's arm and cameras.
    pub fn new(map: &'m Map) -> Self {
        let setup = &map.setup;
        // The world of a reach is shown only the targets asked for: its stream is never drawn.
        let sim = SimWorld::new(
            setup.arm.clone(),
            setup.eyes.clone(),
            setup.config.work_space,
            ChaCha8Rng::seed_from_u64(0),
        );
        Self {
            map,
            world: Traced::new(sim),
            out: ReachTrace::default(),
        }
    }

    /// Reaches `target`, learning off, as `options` say. A target that is not a finite point is
    /// an error; anything else is a [`ReachReport`].
    pub fn reach(
        &mut self,
        target: [f64; 3],
        options: &ReachOptions,
    ) -> Result<ReachReport, Error> {
        let map = self.map;
        let x = DVec3::from_array(target);
        if !x.is_finite() {
            return Err(Error::Options(format!(
                "the target {target:?} is not a finite point"
            )));
        }
        let setup = &map.setup;
        let mut warnings = map.warnings.clone();
        warnings.extend(target_warnings(map, x));
        let corrections = Corrections {
            tolerance: options.until_m.and_then(|m| retinal_tolerance(map, x, m)),
            ..Corrections::up_to(options.corrections)
        };
        let Some(u) = setup.eyes.see(x) else {
            warnings.push("the cameras cannot see the target: the arm did not move".into());
            return Ok(ReachReport::unseen(target, warnings));
        };
        let out = &mut self.out;
        self.world.clear_moves();
        infallible_world(
            map.network
                .reach_corrected(&mut self.world, &u, &corrections, out),
        );
        let lost = out.seen(0).is_none();
        if lost {
            warnings.push(
                "the cameras lost the end effector after the gross move: no correction was made"
                    .into(),
            );
        }
        let d = setup.config.work_space.linear_dimension();
        let position = |k: usize| self.world.moves()[k].position.expect("a simulated move");
        let errors_m: Vec<f64> = (0..out.steps()).map(|k| position(k).distance(x)).collect();
        let error = errors_m[out.kept()];
        Ok(ReachReport {
            target,
            status: if lost {
                Status::Lost
            } else if setup.arm.certainly_unreachable(x) {
                Status::Unreachable
            } else {
                Status::Reached
            },
            winner: out.winner,
            gross_posture: out.posture(0).to_vec(),
            final_posture: out.final_posture().to_vec(),
            final_position: Some(position(out.kept()).to_array()),
            error_m: Some(error),
            error_fraction_of_d: Some(error / d),
            gross_error_m: Some(errors_m[0]),
            corrections: out.kept(),
            stop: (!lost).then_some(match out.stop {
                Stop::Done => "done",
                Stop::Tolerance => "tolerance",
                Stop::NoProgress => "no_progress",
                Stop::Unseen => "lost",
            }),
            errors_m,
            warnings,
        })
    }
}

impl ReachReport {
    /// The report of a target the cameras cannot see: the arm did not move.
    fn unseen(target: [f64; 3], warnings: Vec<String>) -> ReachReport {
        ReachReport {
            target,
            status: Status::TargetUnseen,
            winner: None,
            gross_posture: Vec::new(),
            final_posture: Vec::new(),
            final_position: None,
            error_m: None,
            error_fraction_of_d: None,
            gross_error_m: None,
            corrections: 0,
            stop: None,
            errors_m: Vec::new(),
            warnings,
        }
    }
}

/// Reaches every target, in order: one [`ReachReport`] per target.
pub fn reach_all(
    map: &Map,
    targets: &[[f64; 3]],
    options: &ReachOptions,
) -> Result<Vec<ReachReport>, Error> {
    options.validate()?;
    let mut reacher = Reacher::new(map);
    targets.iter().map(|&t| reacher.reach(t, options)).collect()
}
