//! The network of the paper: one neuron per lattice node holding `w_s`, `theta_s` and `A_s`,
//! and the learning trial that adapts them, [`Network::learn`]: eqs. (1) and (3)-(6) and the
//! Kohonen step, each a call into [`crate::equations`]. Its last step, eqs. (4) and (6) and the
//! Kohonen step over every neuron, runs as one fused pass (`fused`); `reference` is the same
//! trial written plainly, which the tests hold it to, bit for bit.

use glam::DVec3;
use kinematics::PostureSampler;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::VisuomotorError;
use crate::equations::{self, sub4};
use crate::params::{ActiveRemedies, LearningParams, Rule};
use crate::topology::{LatticeTopology, Topology};
use crate::whitening::{Whitened, Whitening};
use world::{Body, Eyes, WorkSpace};

/// Why a trial was skipped. A skipped trial leaves the network untouched (but for its counters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Skip {
    /// The cameras cannot see the target.
    #[error("the cameras cannot see the target")]
    TargetUnseen,
    /// The cameras cannot see the end effector after the gross move.
    #[error("the cameras cannot see the end effector after the gross move")]
    GrossUnseen,
    /// The cameras cannot see the end effector after the fine move.
    #[error("the cameras cannot see the end effector after the fine move")]
    FineUnseen,
}

impl Skip {
    /// Whether the arm moved before the trial was skipped. Then the record's `theta_fine` and
    /// `x_fine` say where it ended (after an unseen gross move, where the gross move put it).
    pub fn arm_moved(self) -> bool {
        !matches!(self, Skip::TargetUnseen)
    }
}

/// Counts kept by the network over its life (saved with the map).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stats {
    /// Learning trials attempted, skipped ones included: the schedules' position `t`.
    pub trials: u64,
    /// Trials whose eq. (3) update was skipped (`|dv|` too small, or a non-finite result).
    pub a_updates_skipped: u64,
    /// Trials skipped because the target was not seen.
    pub unseen_target: u64,
    /// Trials skipped because the end effector was not seen after the gross move.
    pub unseen_gross: u64,
    /// Trials skipped because the end effector was not seen after the fine move.
    pub unseen_fine: u64,
    /// Trials whose `theta*` (eq. 5) was not finite, so that eq. (6) was skipped.
    pub theta_updates_skipped: u64,
    /// Probe moves made (the remedy [`crate::Probe`]): learning-only arm movements. Not written
    /// when 0, so files without remedies keep their bytes.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub probe_moves: u64,
    /// Probe moves whose end effector the cameras did not see (eq. (3) skipped; also counted in
    /// `a_updates_skipped`). Not written when 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unseen_probe: u64,
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

/// The noise stream of trial `t` for the remedies: ChaCha8 keyed by `seed`, stream `2^63 + t`
/// (see [`crate::Remedies`]; never the low streams 0, 1 that callers use for the initial map
/// and the targets, even with the same seed).
pub(crate) fn remedy_rng(seed: u64, trial: u64) -> rand_chacha::ChaCha8Rng {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((1 << 63) | trial);
    rng
}

/// Adds `N(0, sigma^2)` to every entry of `x`, each normal by Box-Muller from two uniform draws
/// (`sqrt(-2 ln u1) cos(2 pi u2)`, `u1` in `(0, 1]`).
pub(crate) fn add_normals<R: Rng>(rng: &mut R, sigma: f64, x: &mut [f64]) {
    for xk in x {
        let u1 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        *xk += sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
    }
}

impl Stats {
    /// Counts a skipped trial.
    fn count(&mut self, skip: Skip) {
        match skip {
            Skip::TargetUnseen => self.unseen_target += 1,
            Skip::GrossUnseen => self.unseen_gross += 1,
            Skip::FineUnseen => self.unseen_fine += 1,
        }
    }
}

/// Everything one trial did, for the experiments. The true positions are the world's; the
/// learner itself only used `u`, `v_i` and `v_f`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialRecord {
    /// The trial's index `t` (the schedules' position when it ran).
    pub trial: u64,
    /// The 3-D target.
    pub target: DVec3,
    /// The target's retinal image.
    pub u: [f64; 4],
    /// The winner `s`.
    pub winner: usize,
    /// The gross posture `theta_s`.
    pub theta_gross: Vec<f64>,
    /// The end effector seen after the gross move.
    pub v_i: [f64; 4],
    /// The end effector after the gross move (true position).
    pub x_gross: DVec3,
    /// The posture after the fine move, `theta_s + dtheta`.
    pub theta_fine: Vec<f64>,
    /// The end effector seen after the fine move.
    pub v_f: [f64; 4],
    /// The end effector after the fine move (true position).
    pub x_fine: DVec3,
    /// Whether eq. (3) was skipped on this trial.
    pub a_update_skipped: bool,
    /// Whether a probe move (the remedy [`crate::Probe`]) was made after the fine move.
    pub probed: bool,
    /// The posture after the probe, `theta_fine + A_s (u - v_f) + xi` (when `probed`).
    pub theta_probe: Vec<f64>,
    /// The end effector after the probe (true position; when `probed`).
    pub x_probe: DVec3,
    /// The end effector seen after the probe (`None` when unseen or no probe).
    pub v_probe: Option<[f64; 4]>,
    /// Whether a joint limit cut the fine move (or the probe): then eq. (3) learnt from the move
    /// executed, `theta_fine - theta_gross`, not from eq. (1)'s.
    pub clamped: bool,
}

impl TrialRecord {
    /// `|x - x_f|`: the error after the fine move, metres.
    pub fn error(&self) -> f64 {
        (self.target - self.x_fine).length()
    }
    /// `|x - x_i|`: the error after the gross move, metres.
    pub fn error_gross(&self) -> f64 {
        (self.target - self.x_gross).length()
    }
}

/// The self-organising visuomotor network: per-neuron state stored as contiguous arrays indexed
/// by neuron (`w[s]`, `theta[s * n ..]`, `a[s * 4n ..]`), the learning parameters and the counters.
#[derive(Clone, Debug)]
pub struct Network<T: Topology = LatticeTopology> {
    pub(crate) topology: T,
    pub(crate) joints: usize,
    pub(crate) w: Vec<[f64; 4]>,
    pub(crate) theta: Vec<f64>,
    pub(crate) a: Vec<f64>,
    pub(crate) params: LearningParams,
    pub(crate) stats: Stats,
    /// The transform every image passes through before the learner sees it (the remedy
    /// [`crate::Remedies::whiten`]); `w` and `A` are in its coordinates.
    pub(crate) whitening: Option<Whitening>,
    scratch: Scratch,
}

#[derive(Clone, Debug, Default)]
struct Scratch {
    h: Vec<f64>,
    h_out: Vec<f64>,
    a_star: Vec<f64>,
    /// The winner's `A_s` after eq. (4), for eq. (5).
    a_new: Vec<f64>,
    theta_star: Vec<f64>,
    /// The executed fine move (remedies only).
    dtheta: Vec<f64>,
    /// The executed probe move (remedies only).
    dtheta_probe: Vec<f64>,
    /// The box pass's tables and floors (lattice topologies).
    boxes: fused::BoxScratch,
    /// `w` transposed for the winner search, kept in step with `w` (or marked as lagging).
    winners: fused::Winners,
}

impl Scratch {
    fn new(w: &[[f64; 4]], joints: usize) -> Self {
        let nodes = w.len();
        Self {
            h: vec![0.0; nodes],
            h_out: vec![0.0; nodes],
            a_star: vec![0.0; joints * 4],
            a_new: vec![0.0; joints * 4],
            theta_star: vec![0.0; joints],
            dtheta: vec![0.0; joints],
            dtheta_probe: vec![0.0; joints],
            boxes: fused::BoxScratch::default(),
            winners: fused::Winners::new(w),
        }
    }
}

impl<T: Topology> Network<T> {
    /// A network from its parts; checks the lengths, that every number is finite, and the params.
    ///
    /// `theta` holds `n` angles per neuron and `a` holds `4 n` entries per neuron (row-major `n x 4`).
    /// `w` and `A` are in retina coordinates: with whitening ([`crate::Remedies::whiten`]) the
    /// transform is estimated from this `w` and the map re-expressed in its coordinates
    /// ([`Network::rewhiten`]).
    pub fn from_parts(
        topology: T,
        joints: usize,
        w: Vec<[f64; 4]>,
        theta: Vec<f64>,
        a: Vec<f64>,
        params: LearningParams,
    ) -> Result<Self, VisuomotorError> {
        let whiten = params.whitens();
        let mut net = Self::assemble(topology, joints, w, theta, a, params, None)?;
        if whiten {
            let by = Whitening::estimate(&net.w, net.spreads())?;
            net.re_express(Some(by));
        }
        Ok(net)
    }

    /// [`Network::from_parts`] with `w` and `A` already in the coordinates of `whitening`
    /// (which the params must ask for exactly when it is given).
    pub(crate) fn assemble(
        topology: T,
        joints: usize,
        w: Vec<[f64; 4]>,
        theta: Vec<f64>,
        a: Vec<f64>,
        params: LearningParams,
        whitening: Option<Whitening>,
    ) -> Result<Self, VisuomotorError> {
        params.validate()?;
        if params.whitens() != whitening.is_some() {
            return Err(VisuomotorError::Invalid {
                field: "whitening".into(),
                expected: format!(
                    "a transform exactly when learning.remedies.whiten is on (it is {})",
                    params.whitens()
                ),
                got: if whitening.is_some() {
                    "a transform"
                } else {
                    "none"
                }
                .into(),
            });
        }
        let nodes = topology.node_count();
        if joints < 2 {
            return Err(VisuomotorError::Invalid {
                field: "joints".into(),
                expected: "at least 2".into(),
                got: joints.to_string(),
            });
        }
        for (field, len, want) in [
            ("w", w.len(), nodes),
            ("theta", theta.len(), nodes * joints),
            ("a", a.len(), nodes * joints * 4),
        ] {
            if len != want {
                return Err(VisuomotorError::Invalid {
                    field: field.into(),
                    expected: format!("{want} numbers ({nodes} neurons, {joints} joints)"),
                    got: len.to_string(),
                });
            }
        }
        let finite = |field: &str, xs: &[f64], per: usize| -> Result<(), VisuomotorError> {
            match xs.iter().position(|x| !x.is_finite()) {
                None => Ok(()),
                Some(i) => Err(VisuomotorError::Invalid {
                    field: format!("{field}[{}][{}]", i / per, i % per),
                    expected: "a finite number".into(),
                    got: xs[i].to_string(),
                }),
            }
        };
        finite("w", w.as_flattened(), 4)?;
        finite("theta", &theta, joints)?;
        finite("a", &a, joints * 4)?;
        Ok(Self {
            scratch: Scratch::new(&w, joints),
            topology,
            joints,
            w,
            theta,
            a,
            params,
            stats: Stats::default(),
            whitening,
        })
    }

    /// The paper's initialisation (`docs/method.md`): `w_s` the images of targets drawn uniformly from the
    /// work space, `theta_s` random convex postures, `A_s` uniform in `[-a, a]` with
    /// `a = params.a_init_scale` (never zero: with `A = 0` nothing is ever learnt).
    ///
    /// With whitening ([`crate::Remedies::whiten`]) the transform is estimated from these `w`,
    /// which are then whitened; `A_s` is drawn in whitened units.
    ///
    /// The draws come from `rng` in a fixed order (all `w`, then all `theta`, then all `A`).
    pub fn random<R: Rng + ?Sized>(
        topology: T,
        joints: usize,
        params: LearningParams,
        init: Init<'_>,
        rng: &mut R,
    ) -> Result<Self, VisuomotorError> {
        let nodes = topology.node_count();
        let mut w = Vec::with_capacity(nodes);
        while w.len() < nodes {
            let mut tries = 0;
            let u = loop {
                if let Some(u) = init.eyes.see(init.work_space.sample(rng)) {
                    break u;
                }
                tries += 1;
                if tries == 1000 {
                    return Err(VisuomotorError::Invalid {
                        field: "work_space".into(),
                        expected: "a box the cameras see".into(),
                        got: "1000 targets in a row unseen".into(),
                    });
                }
            };
            w.push(u);
        }
        let mut theta = Vec::with_capacity(nodes * joints);
        for _ in 0..nodes {
            let posture = init.postures.sample(joints, rng);
            debug_assert!(
                !matches!(init.postures, PostureSampler::Convex(_))
                    || kinematics::is_convex(&posture)
            );
            theta.extend_from_slice(&posture);
        }
        let s = params.a_init_scale;
        let a = (0..nodes * joints * 4)
            .map(|_| rng.random_range(-s..=s))
            .collect();
        let spreads = whiten::spreads_of(&topology);
        let whitening = (params.whitens())
            .then(|| Whitening::estimate(&w, spreads))
            .transpose()?;
        if let Some(by) = &whitening {
            for u in &mut w {
                *u = by.apply(u);
            }
        }
        Self::assemble(topology, joints, w, theta, a, params, whitening)
    }

    /// The number of joints `n`.
    pub fn joints(&self) -> usize {
        self.joints
    }
    /// The number of neurons.
    pub fn node_count(&self) -> usize {
        self.w.len()
    }
    /// The topology.
    pub fn topology(&self) -> &T {
        &self.topology
    }
    /// The learning parameters.
    pub fn params(&self) -> &LearningParams {
        &self.params
    }
    /// Replaces the learning parameters (e.g. to switch the rule of a trained map).
    ///
    /// Switching whitening ([`crate::Remedies::whiten`]) on estimates the transform from the
    /// map's `w` and re-expresses the map in its coordinates; switching it off re-expresses the
    /// map in retina coordinates. Either way the map reaches the same postures but for the
    /// winner search ([`Network::rewhiten`]).
    pub fn set_params(&mut self, params: LearningParams) -> Result<(), VisuomotorError> {
        params.validate()?;
        self.whiten_for(&params)?;
        self.params = params;
        Ok(())
    }

    /// The counters.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
    /// `w_s`: neuron `s`'s point in the 4-D input space.
    pub fn w(&self, s: usize) -> &[f64; 4] {
        &self.w[s]
    }
    /// All `w`, indexed by neuron.
    pub fn ws(&self) -> &[[f64; 4]] {
        &self.w
    }
    /// `theta_s`: neuron `s`'s posture.
    pub fn theta(&self, s: usize) -> &[f64] {
        &self.theta[s * self.joints..(s + 1) * self.joints]
    }
    /// `A_s`: neuron `s`'s Jacobian estimate, row-major `n x 4`.
    pub fn a(&self, s: usize) -> &[f64] {
        let m = self.joints * 4;
        &self.a[s * m..(s + 1) * m]
    }

    /// Every number of the map, in storage order: all `w`, then all `theta`, then all `A`.
    pub fn numbers(&self) -> impl Iterator<Item = f64> + '_ {
        self.w
            .as_flattened()
            .iter()
            .chain(&self.theta)
            .chain(&self.a)
            .copied()
    }

    /// Whether every number in the network is finite.
    pub fn is_finite(&self) -> bool {
        self.numbers().all(f64::is_finite)
    }

    /// Whether the winner search's index lags behind `w`: a trial whose neighbourhood moves most
    /// of the lattice leaves it so, for the next trial's search to scan `w` (the same winner)
    /// instead of the index being refilled.
    pub fn winner_index_lags(&self) -> bool {
        self.scratch.winners.lags()
    }

    /// Brings the winner search's index up to date with `w` ([`Network::winner_index_lags`]):
    /// worth it before many reaches with learning off. Changes no result.
    pub fn sync_winner_index(&mut self) {
        if self.scratch.winners.lags() {
            self.scratch.winners.refill(&self.w);
        }
    }

    /// The winner `s = argmin_r |u - w_r|`.
    pub fn winner(&self, u: &[f64; 4]) -> usize {
        let s = self.scratch.winners.winner(&self.w, u);
        debug_assert_eq!(s, som_lattice::winner(&self.w, u));
        s
    }

    /// Lattice smoothness (`docs/method.md`, "Measures"): the mean `|theta_r - theta_r'|` over adjacent neurons.
    pub fn lattice_smoothness(&self) -> f64 {
        let pairs = self.topology.adjacent_pairs();
        if pairs.is_empty() {
            return 0.0;
        }
        let sum: f64 = pairs
            .iter()
            .map(|&(r, q)| {
                self.theta(r)
                    .iter()
                    .zip(self.theta(q))
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
        sum / pairs.len() as f64
    }

    /// The gross move: the target seen at `u`, the winner `s`, its posture `theta_s` seen at `v_i`.
    ///
    /// When `v_i` is unseen the arm stays there (no fine move without `v_i`): `rec.theta_fine`
    /// and `rec.x_fine` say so.
    fn gross_move<A: Body + ?Sized, E: Eyes + ?Sized>(
        &self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        assert_eq!(
            arm.joint_count(),
            self.joints,
            "the arm's joint count differs from the network's"
        );
        let eyes = &Whitened::new(eyes, self.whitening.as_ref());
        rec.trial = self.stats.trials;
        rec.target = target;
        rec.a_update_skipped = false;
        rec.probed = false;
        rec.v_probe = None;
        rec.clamped = false;
        rec.u = eyes.see(target).ok_or(Skip::TargetUnseen)?;
        rec.winner = self.winner(&rec.u);
        rec.theta_gross.clear();
        rec.theta_gross.extend_from_slice(self.theta(rec.winner));
        clamp_into(&mut rec.theta_gross, arm.joint_limits());
        rec.x_gross = arm.end_effector(&rec.theta_gross);
        let Some(v_i) = eyes.see(rec.x_gross) else {
            rec.theta_fine.clone_from(&rec.theta_gross);
            rec.x_fine = rec.x_gross;
            return Err(Skip::GrossUnseen);
        };
        rec.v_i = v_i;
        Ok(())
    }

    /// The fine move after a seen gross move, eq. (1): `theta_s + A_s (u - v_i)`, seen at `v_f`
    /// (the old rule: `A_s (u - w_s)`).
    fn fine_move<A: Body + ?Sized, E: Eyes + ?Sized>(
        &self,
        arm: &A,
        eyes: &E,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        let eyes = &Whitened::new(eyes, self.whitening.as_ref());
        let s = rec.winner;
        let from = match self.params.rule {
            Rule::New => rec.v_i,
            Rule::Old => self.w[s],
        };
        rec.theta_fine.resize(self.joints, 0.0);
        equations::fine_move(self.a(s), &rec.u, &from, &mut rec.theta_fine);
        for (t, g) in rec.theta_fine.iter_mut().zip(&rec.theta_gross) {
            *t += g;
        }
        rec.clamped = clamp_into(&mut rec.theta_fine, arm.joint_limits());
        rec.x_fine = arm.end_effector(&rec.theta_fine);
        rec.v_f = eyes.see(rec.x_fine).ok_or(Skip::FineUnseen)?;
        Ok(())
    }

    /// The fine move of a trial with remedies in force (`act`), after a seen gross move: eq. (1)'s
    /// `dtheta`, scaled into the trust region ([`equations::trust_region`]), plus exploration
    /// noise; then, with a probe, the learning-only second move `A_s (u - v_f) + xi`. The
    /// executed moves are kept in the scratch for eq. (3).
    fn fine_move_remedied<A: Body + ?Sized, E: Eyes + ?Sized>(
        &mut self,
        arm: &A,
        eyes: &E,
        rec: &mut TrialRecord,
        act: &ActiveRemedies,
    ) -> Result<(), Skip> {
        let eyes = &Whitened::new(eyes, self.whitening.as_ref());
        let (s, n) = (rec.winner, self.joints);
        let from = match self.params.rule {
            Rule::New => rec.v_i,
            Rule::Old => self.w[s],
        };
        let a_s = &self.a[s * 4 * n..(s + 1) * 4 * n];
        let sc = &mut self.scratch;
        let mut rng = remedy_rng(act.seed, rec.trial);
        equations::fine_move(a_s, &rec.u, &from, &mut sc.dtheta);
        if let Some(max) = act.max_fine_move {
            equations::trust_region(&mut sc.dtheta, max);
        }
        if let Some(sigma) = act.explore {
            add_normals(&mut rng, sigma, &mut sc.dtheta);
        }
        rec.theta_fine.clear();
        rec.theta_fine
            .extend(sc.dtheta.iter().zip(&rec.theta_gross).map(|(d, g)| d + g));
        if clamp_into(&mut rec.theta_fine, arm.joint_limits()) {
            rec.clamped = true;
            executed(&mut sc.dtheta, &rec.theta_fine, &rec.theta_gross);
        }
        rec.x_fine = arm.end_effector(&rec.theta_fine);
        rec.v_f = eyes.see(rec.x_fine).ok_or(Skip::FineUnseen)?;
        if let Some(sigma) = act.probe {
            rec.probed = true;
            self.stats.probe_moves += 1;
            equations::fine_move(a_s, &rec.u, &rec.v_f, &mut sc.dtheta_probe);
            if sigma > 0.0 {
                add_normals(&mut rng, sigma, &mut sc.dtheta_probe);
            }
            rec.theta_probe.clear();
            rec.theta_probe.extend(
                sc.dtheta_probe
                    .iter()
                    .zip(&rec.theta_fine)
                    .map(|(d, f)| d + f),
            );
            if clamp_into(&mut rec.theta_probe, arm.joint_limits()) {
                rec.clamped = true;
                executed(&mut sc.dtheta_probe, &rec.theta_probe, &rec.theta_fine);
            }
            rec.x_probe = arm.end_effector(&rec.theta_probe);
            rec.v_probe = eyes.see(rec.x_probe);
            if rec.v_probe.is_none() {
                self.stats.unseen_probe += 1;
            }
        }
        Ok(())
    }

    /// Reaches `target` with learning off: the same gross and fine moves, the network untouched.
    /// The final posture is `rec.theta_fine` (Fig. 3's posture paths, using a trained map).
    ///
    /// When a move is not seen, `rec` still holds the posture the arm took (after an unseen
    /// gross move, the gross posture: there is no fine move without `v_i`).
    pub fn reach<A: Body + ?Sized, E: Eyes + ?Sized>(
        &self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        self.gross_move(arm, eyes, target, rec)?;
        self.fine_move(arm, eyes, rec)
    }

    /// One learning trial (`docs/method.md`, "The trial"): see the target, gross and fine move (eq. 1), then eq. (3),
    /// eq. (4), eq. (5), eq. (6) and the Kohonen step `w_r += eps h_rs (u - w_r)`.
    ///
    /// `rec` is filled as far as the trial got (its buffers are reused: no allocation once warm).
    /// A skipped trial advances the trial counter and leaves the neurons untouched.
    ///
    /// With [`LearningParams::remedies`] in force on this trial, the fine move is the remedied one
    /// (trust region, exploration noise, probe; see [`crate::Remedies`]) and eq. (3) is written
    /// for the executed move ([`equations::jacobian_update_executed`]); with none in force the
    /// trial is the paper's, to the bit.
    ///
    /// # Joint limits
    /// When the arm has [`Body::joint_limits`], no posture outside them is ever executed, by one
    /// rule (the paper's arm has none, and the paper says nothing of them):
    /// - every executed posture is clamped into the limits, angle by angle: the gross move
    ///   `clamp(theta_s)`, the fine move `clamp(theta_gross + dtheta)` (and a probe likewise);
    /// - when a clamp cut the fine move (`rec.clamped`), eq. (3) is written for the move the arm
    ///   executed, `dtheta = theta_fine - theta_gross`:
    ///   `A* = A_s + (dtheta - A_s dv) dv^T / |dv|^2` ([`equations::jacobian_update_executed`]
    ///   with step 1 and no damping), so that `A* dv` is the executed move;
    /// - eq. (5)'s `theta*` is clamped into the limits, so eq. (6), a convex step toward it,
    ///   keeps every `theta_r` that starts within them within them.
    pub fn learn<A: Body + ?Sized, E: Eyes + ?Sized>(
        &mut self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        let active = (self.params.remedies.as_ref()).and_then(|r| r.at(self.stats.trials));
        let moved = self
            .gross_move(arm, eyes, target, rec)
            .and_then(|()| match &active {
                None => self.fine_move(arm, eyes, rec),
                Some(act) => self.fine_move_remedied(arm, eyes, rec, act),
            });
        self.stats.trials += 1;
        if let Err(skip) = moved {
            self.stats.count(skip);
            return Err(skip);
        }

        let p = &self.params;
        let (eps, sigma, eps_out, sigma_out) = p.rates(rec.trial);
        let (s, n, m) = (rec.winner, self.joints, 4 * self.joints);
        let sc = &mut self.scratch;
        // On a lattice `h'` is computed in the pass below, only where it can change a bit;
        // `h'_ss` is exactly 1 there (a product of factors `exp(0) = 1`).
        let boxed = self.topology.lattice().is_some();
        let h_out_s = if boxed {
            1.0
        } else {
            self.topology.neighbourhood(s, sigma_out, &mut sc.h_out);
            self.topology.neighbourhood(s, sigma, &mut sc.h);
            sc.h_out[s]
        };
        let w_s = self.w[s];
        let dv = sub4(&rec.v_f, &rec.v_i);

        // Eq. (3): A*, the winner's improved Jacobian estimate; with remedies, for the executed
        // move (the probe's, when it probed).
        let a_s = &mut self.a[s * m..(s + 1) * m];
        let has_a_star = match &active {
            None if rec.clamped => {
                executed(&mut sc.dtheta, &rec.theta_fine, &rec.theta_gross);
                equations::jacobian_update_executed(
                    a_s,
                    &sc.dtheta,
                    &dv,
                    1.0,
                    0.0,
                    p.dv_min,
                    &mut sc.a_star,
                )
            }
            None => {
                let residual = equations::jacobian_residual(p.rule, &rec.u, &rec.v_f, &w_s, &dv);
                equations::jacobian_update(a_s, &residual, &dv, p.dv_min, &mut sc.a_star)
            }
            Some(act) => {
                let (moved_by, seen) = match (rec.probed, rec.v_probe) {
                    (false, _) => (&sc.dtheta, Some(dv)),
                    (true, v_p) => (&sc.dtheta_probe, v_p.map(|v_p| sub4(&v_p, &rec.v_f))),
                };
                seen.is_some_and(|dv| {
                    equations::jacobian_update_executed(
                        a_s,
                        moved_by,
                        &dv,
                        act.step,
                        act.damping,
                        p.dv_min,
                        &mut sc.a_star,
                    )
                })
            }
        };

        // Eq. (4) for the winner: the new A_s that eq. (5) needs. With sharing, the pass below
        // applies eq. (4) to every neuron, the winner by this same expression.
        sc.a_new.copy_from_slice(a_s);
        if has_a_star {
            let g = if p.share_a {
                eps_out * h_out_s
            } else {
                eps_out
            };
            equations::step_toward(&mut sc.a_new, &sc.a_star, g);
            if !p.share_a {
                a_s.copy_from_slice(&sc.a_new);
                sc.boxes.floor_out.lower(&sc.a_new);
            }
        } else {
            rec.a_update_skipped = true;
            self.stats.a_updates_skipped += 1;
        }

        // Eq. (5): theta*, with the new A_s.
        let e = equations::posture_error(p.rule, p.eq5, &rec.u, &rec.v_i, &rec.v_f, &w_s);
        let theta_s = &self.theta[s * n..(s + 1) * n];
        let has_theta_star = equations::posture_target(theta_s, &sc.a_new, &e, &mut sc.theta_star);
        clamp_into(&mut sc.theta_star, arm.joint_limits());
        if !has_theta_star {
            self.stats.theta_updates_skipped += 1;
        }

        // Eq. (4) (when shared) and eq. (6) for every neuron, and the Kohonen step:
        // `equations::step_toward` and `equations::kohonen_move` on each neuron that can change.
        // On a lattice, only the boxes where a bit can change; else (or without a box proof)
        // one pass over every neuron.
        let mut pass = fused::Pass {
            a_star: (has_a_star && p.share_a).then_some(&sc.a_star[..]),
            theta_star: has_theta_star.then_some(&sc.theta_star[..]),
            eps_out,
            h_out: &[],
            eps,
            h: &[],
            u: &rec.u,
            cut_out: p.neighbourhood.cutoff(),
            cut: p.neighbourhood.cutoff(),
        };
        let done = match self.topology.lattice() {
            Some(lattice) if boxed => fused::BoxPass {
                pass: fused::Pass { ..pass },
                lattice,
                winner: s,
                sigma,
                sigma_out,
                trial: rec.trial,
            }
            .run(
                &mut sc.boxes,
                &mut sc.winners,
                n,
                (&mut self.a, &mut self.theta, &mut self.w),
            ),
            _ => false,
        };
        if !done {
            if boxed {
                self.topology.neighbourhood(s, sigma_out, &mut sc.h_out);
                self.topology.neighbourhood(s, sigma, &mut sc.h);
            }
            pass.h_out = &sc.h_out;
            pass.h = &sc.h;
            pass.run(n, &mut self.a, &mut self.theta, &mut self.w);
            sc.winners.refill(&self.w);
        }
        debug_assert!(self.is_finite(), "a non-finite number entered the network");
        Ok(())
    }
}

/// Clamps every angle of `theta` into its joint's `[lo, hi]` (no limits: untouched); whether
/// any moved.
fn clamp_into(theta: &mut [f64], limits: Option<&[[f64; 2]]>) -> bool {
    let Some(limits) = limits else {
        return false;
    };
    let mut moved = false;
    for (t, &[lo, hi]) in theta.iter_mut().zip(limits) {
        let c = t.clamp(lo, hi);
        moved |= c != *t;
        *t = c;
    }
    moved
}

/// `dtheta = to - from`: the move an arm executed.
fn executed(dtheta: &mut Vec<f64>, to: &[f64], from: &[f64]) {
    dtheta.clear();
    dtheta.extend(to.iter().zip(from).map(|(t, f)| t - f));
}

/// What [`Network::random`] draws its initial state from.
#[derive(Clone, Copy)]
pub struct Init<'a> {
    /// The eyes that see the work space (for `w`).
    pub eyes: &'a dyn Eyes,
    /// The work space whose image `w` is spread over.
    pub work_space: &'a WorkSpace,
    /// The sampler of convex postures (for `theta`).
    pub postures: &'a PostureSampler,
}

mod corrections;
mod fused;
mod whiten;

pub use corrections::{Corrections, Reaching, Stop};
#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
