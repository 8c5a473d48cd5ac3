//! The network of the paper: one neuron per lattice node holding `w_s`, `theta_s` and `A_s`,
//! and the learning trial that adapts them (eqs. 1-6 and the Kohonen step).

use glam::DVec3;
use kinematics::PostureSampler;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::VisuomotorError;
use crate::equations::{fine_move, jacobian_update, mat_vec, step_toward, sub4};
use crate::params::{Eq5Reading, LearningParams, Rule};
use crate::topology::{LatticeTopology, Topology};
use crate::world::{Arm, Eyes, WorkSpace};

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
    tmp: Vec<f64>,
}

impl Scratch {
    fn new(nodes: usize, joints: usize) -> Self {
        Self {
            h: vec![0.0; nodes],
            h_out: vec![0.0; nodes],
            a_star: vec![0.0; joints * 4],
            a_new: vec![0.0; joints * 4],
            theta_star: vec![0.0; joints],
            tmp: vec![0.0; joints],
        }
    }
}

impl<T: Topology> Network<T> {
    /// A network from its parts; checks the lengths, that every number is finite, and the params.
    ///
    /// `theta` holds `n` angles per neuron and `a` holds `4 n` entries per neuron (row-major `n x 4`).
    pub fn from_parts(
        topology: T,
        joints: usize,
        w: Vec<[f64; 4]>,
        theta: Vec<f64>,
        a: Vec<f64>,
        params: LearningParams,
    ) -> Result<Self, VisuomotorError> {
        params.validate()?;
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
            scratch: Scratch::new(nodes, joints),
            topology,
            joints,
            w,
            theta,
            a,
            params,
            stats: Stats::default(),
        })
    }

    /// The paper's initialisation (spec §2): `w_s` the images of targets drawn uniformly from the
    /// work space, `theta_s` random convex postures, `A_s` uniform in `[-a, a]` with
    /// `a = params.a_init_scale` (never zero: with `A = 0` nothing is ever learnt).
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
            debug_assert!(kinematics::is_convex(&posture));
            theta.extend_from_slice(&posture);
        }
        let s = params.a_init_scale;
        let a = (0..nodes * joints * 4)
            .map(|_| rng.random_range(-s..=s))
            .collect();
        Self::from_parts(topology, joints, w, theta, a, params)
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
    pub fn set_params(&mut self, params: LearningParams) -> Result<(), VisuomotorError> {
        params.validate()?;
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

    /// The winner `s = argmin_r |u - w_r|`.
    pub fn winner(&self, u: &[f64; 4]) -> usize {
        som_lattice::winner(&self.w, u)
    }

    /// Lattice smoothness (spec §4): the mean `|theta_r - theta_r'|` over adjacent neurons.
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

    /// The gross move: the winner's posture `theta_s`, seen at `v_i`.
    fn gross_move<A: Arm + ?Sized, E: Eyes + ?Sized>(
        &self,
        arm: &A,
        eyes: &E,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        rec.theta_gross.clear();
        rec.theta_gross.extend_from_slice(self.theta(rec.winner));
        rec.x_gross = arm.end_effector(&rec.theta_gross);
        rec.v_i = eyes.see(rec.x_gross).ok_or(Skip::GrossUnseen)?;
        Ok(())
    }

    /// Both moves of a trial, learning or not. New rule: eq. (1), `dtheta = A_s (u - v_i)`;
    /// old rule: `dtheta = A_s (u - w_s)`.
    fn moves<A: Arm + ?Sized, E: Eyes + ?Sized>(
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
        rec.trial = self.stats.trials;
        rec.target = target;
        rec.a_update_skipped = false;
        rec.u = eyes.see(target).ok_or(Skip::TargetUnseen)?;
        rec.winner = self.winner(&rec.u);
        if let Err(skip) = self.gross_move(arm, eyes, rec) {
            // No fine move without v_i: the arm stays where the gross move put it.
            rec.theta_fine.clone_from(&rec.theta_gross);
            rec.x_fine = rec.x_gross;
            return Err(skip);
        }
        let s = rec.winner;
        rec.theta_fine.resize(self.joints, 0.0);
        let from = match self.params.rule {
            Rule::New => rec.v_i,
            Rule::Old => self.w[s],
        };
        fine_move(self.a(s), &rec.u, &from, &mut rec.theta_fine);
        for (t, g) in rec.theta_fine.iter_mut().zip(&rec.theta_gross) {
            *t += g;
        }
        rec.x_fine = arm.end_effector(&rec.theta_fine);
        rec.v_f = eyes.see(rec.x_fine).ok_or(Skip::FineUnseen)?;
        Ok(())
    }

    /// Reaches `target` with learning off: the same gross and fine moves, the network untouched.
    /// The final posture is `rec.theta_fine` (Fig. 3's posture paths, using a trained map).
    ///
    /// When a move is not seen, `rec` still holds the posture the arm took (after an unseen
    /// gross move, the gross posture: there is no fine move without `v_i`).
    pub fn reach<A: Arm + ?Sized, E: Eyes + ?Sized>(
        &self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        self.moves(arm, eyes, target, rec)
    }

    /// One learning trial (spec §1): see the target, gross and fine move, then eq. (3), eq. (4),
    /// eq. (5), eq. (6) and the Kohonen step `w_r += eps h_rs (u - w_r)`.
    ///
    /// `rec` is filled as far as the trial got (its buffers are reused: no allocation once warm).
    /// A skipped trial advances the trial counter and leaves the neurons untouched.
    pub fn learn<A: Arm + ?Sized, E: Eyes + ?Sized>(
        &mut self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        let outcome = self.moves(arm, eyes, target, rec);
        self.stats.trials += 1;
        if let Err(skip) = outcome {
            match skip {
                Skip::TargetUnseen => self.stats.unseen_target += 1,
                Skip::GrossUnseen => self.stats.unseen_gross += 1,
                Skip::FineUnseen => self.stats.unseen_fine += 1,
            }
            return Err(skip);
        }
        self.adapt(rec);
        debug_assert!(self.is_finite(), "a non-finite number entered the network");
        Ok(())
    }

    /// The learning step of a trial whose moves were all seen.
    fn adapt(&mut self, rec: &mut TrialRecord) {
        let p = &self.params;
        let t = rec.trial as f64;
        let (eps, sigma) = (p.eps.at(t, p.t_max), p.sigma.at(t, p.t_max));
        let (eps_out, sigma_out) = (p.eps_out.at(t, p.t_max), p.sigma_out.at(t, p.t_max));
        let (s, n) = (rec.winner, self.joints);
        let m = 4 * n;
        let dv = sub4(&rec.v_f, &rec.v_i);
        let w_s = self.w[s];
        // Retinal residual of the executed move: eq. (3) for the new rule; for the old rule
        // dtheta = A_s (u - w_s), so dtheta - A_s dv = A_s (u - w_s - dv).
        let residual = match p.rule {
            Rule::New => sub4(&rec.u, &rec.v_f),
            Rule::Old => sub4(&sub4(&rec.u, &w_s), &dv),
        };
        let sc = &mut self.scratch;
        self.topology.neighbourhood(s, sigma_out, &mut sc.h_out);
        self.topology.neighbourhood(s, sigma, &mut sc.h);

        // eq. (3), then eq. (4). With sharing, eq. (4) itself runs in the single pass below; the
        // winner's new A_s, which eq. (5) needs first, is computed here by the same expression.
        let a_s = &self.a[s * m..(s + 1) * m];
        let share_a = if jacobian_update(a_s, &residual, &dv, p.dv_min, &mut sc.a_star) {
            if p.share_a {
                sc.a_new.copy_from_slice(a_s);
                step_toward(&mut sc.a_new, &sc.a_star, eps_out * sc.h_out[s]);
                true
            } else {
                step_toward(&mut self.a[s * m..(s + 1) * m], &sc.a_star, eps_out);
                sc.a_new.copy_from_slice(&self.a[s * m..(s + 1) * m]);
                false
            }
        } else {
            rec.a_update_skipped = true;
            self.stats.a_updates_skipped += 1;
            sc.a_new.copy_from_slice(a_s);
            false
        };

        // eq. (5) with the improved A_s, then eq. (6).
        let theta_s = &self.theta[s * n..(s + 1) * n];
        let e = match (p.rule, p.eq5) {
            (Rule::Old, _) => sub4(&rec.u, &rec.v_f),
            (Rule::New, Eq5Reading::Derived) => sub4(&w_s, &rec.v_i),
            (Rule::New, Eq5Reading::Printed) => sub4(&w_s, &rec.u),
            // A (u - v_i) + A (w_s - v_f) = A (u - v_i + w_s - v_f)
            (Rule::New, Eq5Reading::Full) => {
                let a = sub4(&rec.u, &rec.v_i);
                let b = sub4(&w_s, &rec.v_f);
                [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
            }
        };
        mat_vec(&sc.a_new, &e, &mut sc.tmp);
        let mut finite = true;
        for ((ts, &th), &d) in sc.theta_star.iter_mut().zip(theta_s).zip(&sc.tmp) {
            *ts = th + d;
            finite &= ts.is_finite();
        }
        if !finite {
            self.stats.theta_updates_skipped += 1;
        }

        // Eqs. (4) and (6) and the Kohonen step `w_r += eps h_rs (u - w_r)` in one pass.
        let pass = Pass {
            a_star: share_a.then_some(&sc.a_star[..]),
            theta_star: finite.then_some(&sc.theta_star[..]),
            eps_out,
            h_out: &sc.h_out,
            eps,
            h: &sc.h,
            u: &rec.u,
            cut_out: p.neighbourhood.cutoff(),
            cut: p.neighbourhood.cutoff(),
        };
        pass.run(n, &mut self.a, &mut self.theta, &mut self.w);
    }
}

/// `2^-k` for `0 <= k <= 1022`, exactly.
const fn pow2_neg(k: u64) -> f64 {
    f64::from_bits((1023 - k) << 52)
}

/// Factors below this (`eps h < 2^-57`) leave `1 - eps h` exactly 1 and move a number `y` by less
/// than half its ulp unless the update's other operand is large relative to `y`: the test of
/// [`Pass::still`].
const TINY: f64 = pow2_neg(57);
/// Below this `h` the Kohonen step's products approach the subnormal range.
const W_TINY: f64 = pow2_neg(900);
/// `2^-56`, the margin of [`Pass::still`].
const MARGIN: f64 = pow2_neg(56);
/// Numbers smaller than this in magnitude (zeros included) are never proven still: near the
/// subnormal range the absolute rounding error of a product is no longer negligible.
const Y_MIN: f64 = pow2_neg(1000);

/// The shared update of every neuron `r` after a trial, in one pass over the neurons:
/// eq. (4) `A_r += eps' h'_rs (A* - A_r)` (if `a_star`), eq. (6) `theta_r += eps' h'_rs
/// (theta* - theta_r)` (if `theta_star`) and the Kohonen step `w_r = (1 - a) w_r + a u` with
/// `a = eps h_rs`: the same expressions as [`crate::equations::share_output`] and
/// [`som_lattice::kohonen_step`], so the same numbers to the bit.
///
/// Exact mode (`cut = cut_out = 0`) skips only neurons whose update provably leaves every bit in
/// place: a factor that is exactly 0 (adding `0 * x` is the identity; the one bit it could change
/// is the sign of a stored `-0.0`, which no trial produces), or one so small that every product
/// rounds away ([`Pass::still`]). That second test is what keeps subnormal `h` (about 70 ns per
/// operation on this CPU) out of the late trials. The truncated mode also skips neurons whose
/// `h'` (for `A`, `theta`) or `h` (for `w`) is below its cutoff.
struct Pass<'a> {
    a_star: Option<&'a [f64]>,
    theta_star: Option<&'a [f64]>,
    eps_out: f64,
    h_out: &'a [f64],
    eps: f64,
    h: &'a [f64],
    u: &'a [f64; 4],
    /// `h'` below this is skipped (0 in the exact mode).
    cut_out: f64,
    /// `h` below this is skipped (0 in the exact mode).
    cut: f64,
}

/// The smallest `|y|` of `ys` (NaN never occurs: the network is finite). Two independent lanes
/// (`a < b ? a : b`, the form of `minpd`) so the compiler vectorises instead of chaining.
#[inline(always)]
fn min_abs(ys: &[f64]) -> f64 {
    let mut m = [f64::INFINITY; 2];
    let mut pairs = ys.chunks_exact(2);
    for p in &mut pairs {
        for j in 0..2 {
            let y = p[j].abs();
            m[j] = if y < m[j] { y } else { m[j] };
        }
    }
    for &y in pairs.remainder() {
        let y = y.abs();
        m[0] = if y < m[0] { y } else { m[0] };
    }
    if m[0] < m[1] { m[0] } else { m[1] }
}

/// The largest `|y|` of `ys`.
#[inline(always)]
fn max_abs(ys: &[f64]) -> f64 {
    ys.iter().fold(0.0, |m: f64, y| m.max(y.abs()))
}

impl Pass<'_> {
    /// Whether an update with factor `f = fl(eps h) <= h` (as `h < TINY`) provably leaves every `y`
    /// of a row unchanged, to the bit, given `y_min = min |y|` and `scale = fl(2^-56 / T)`, where
    /// `T` bounds the other operand (`|y* |` for eqs. 4 and 6, `|u|` for the Kohonen step).
    ///
    /// Kohonen step `y = fl(fl(1 - f) y + fl(f u))`: `1 - f` rounds to 1 as `f < 2^-54`, so `y` is
    /// unchanged if `p = fl(f u)` is below half of `y`'s ulp, i.e. if `|p| < |y| 2^-54`. Eqs. (4)
    /// and (6), `y + fl(f fl(y* - y))`: `|p| <= h (T + |y|)(1 + 2^-53)^2 + 2^-1075` (the last term
    /// the absolute error of a subnormal product). With `h < fl(y_min scale)` and `h < 2^-57` this
    /// is below `|y| (2^-56 + 2^-57)(1 + 2^-50) + 2^-1075 < |y| 2^-54` for `|y| >= 2^-1000`.
    #[inline(always)]
    fn still(h: f64, y_min: f64, scale: f64) -> bool {
        // Only compares and one product of normal numbers: a subnormal `h` is never multiplied.
        y_min >= Y_MIN && h < y_min * scale
    }

    /// `fl(2^-56 / t)` (`+inf` for `t = 0`: then the products are exact zeros).
    #[inline(always)]
    fn scale(t: f64) -> f64 {
        MARGIN / t
    }

    /// One neuron: eqs. (4) and (6) on its rows `ar`, `tr` with factor `h'` = `ho`, the Kohonen
    /// step on `wr` with `h` = `hr`. `TRUNC` adds the cutoffs (a constant, so the exact mode
    /// carries no extra compare). Called with rows of a fixed length, it unrolls and vectorises.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn node<const TRUNC: bool>(
        &self,
        (ar, tr, wr): (&mut [f64], &mut [f64], &mut [f64; 4]),
        (ho, hr): (f64, f64),
        (a_star, t_star): (Option<&[f64]>, Option<&[f64]>),
        u: &[f64; 4],
        (out_scale, w_scale): (f64, f64),
    ) {
        let outputs = a_star.is_some() || t_star.is_some();
        // Usually `h' >= 2^-57` (a wide neighbourhood) or exactly 0 (a narrow one).
        let out_live = if ho >= TINY {
            !TRUNC || ho >= self.cut_out
        } else {
            ho != 0.0 && (!TRUNC || ho >= self.cut_out) && {
                let ya = if a_star.is_some() {
                    min_abs(ar)
                } else {
                    f64::INFINITY
                };
                let yt = if t_star.is_some() {
                    min_abs(tr)
                } else {
                    f64::INFINITY
                };
                !Self::still(ho, ya.min(yt), out_scale)
            }
        };
        if outputs && out_live {
            // Only now `eps' h'`: for a subnormal `h'` it would itself cost ~70 ns.
            let g = self.eps_out * ho;
            if g != 0.0 {
                if let Some(t) = a_star {
                    for (yk, &tk) in ar.iter_mut().zip(t) {
                        *yk += g * (tk - *yk);
                    }
                }
                if let Some(t) = t_star {
                    for (yk, &tk) in tr.iter_mut().zip(t) {
                        *yk += g * (tk - *yk);
                    }
                }
            }
        }
        // For `w` the test costs about what the update does: only worth it where the update would
        // take subnormal operands (`eps h`, `eps h u`) at ~70 ns each.
        let w_live = if hr >= W_TINY {
            !TRUNC || hr >= self.cut
        } else {
            hr != 0.0 && (!TRUNC || hr >= self.cut) && !Self::still(hr, min_abs(wr), w_scale)
        };
        if w_live {
            let ak = self.eps * hr;
            if ak != 0.0 {
                let b = 1.0 - ak;
                for k in 0..4 {
                    wr[k] = b * wr[k] + ak * u[k];
                }
            }
        }
    }

    /// `(out_scale, w_scale)` of [`Pass::still`] for this trial's targets and input.
    fn scales(&self) -> (f64, f64) {
        let t = max_abs(self.a_star.unwrap_or(&[])).max(max_abs(self.theta_star.unwrap_or(&[])));
        (Self::scale(t), Self::scale(max_abs(self.u)))
    }

    /// The pass over all neurons, exact or truncated.
    fn run(&self, n: usize, a: &mut [f64], theta: &mut [f64], w: &mut [[f64; 4]]) {
        match (n, self.cut > 0.0 || self.cut_out > 0.0) {
            (3, false) => self.run_fixed::<3, 12, false>(a, theta, w),
            (5, false) => self.run_fixed::<5, 20, false>(a, theta, w),
            (7, false) => self.run_fixed::<7, 28, false>(a, theta, w),
            (3, true) => self.run_fixed::<3, 12, true>(a, theta, w),
            (5, true) => self.run_fixed::<5, 20, true>(a, theta, w),
            (7, true) => self.run_fixed::<7, 28, true>(a, theta, w),
            (_, false) => self.run_dyn::<false>(n, a, theta, w),
            (_, true) => self.run_dyn::<true>(n, a, theta, w),
        }
    }

    /// The pass for `N` joints (`M = 4 N`): fixed-size rows unroll and vectorise.
    fn run_fixed<const N: usize, const M: usize, const TRUNC: bool>(
        &self,
        a: &mut [f64],
        theta: &mut [f64],
        w: &mut [[f64; 4]],
    ) {
        let nodes = w.len();
        assert!(a.len() == nodes * M && theta.len() == nodes * N && self.h.len() == nodes);
        assert!(self.h_out.len() == nodes);
        // Local copies: provably not aliased with the rows, so the row loops vectorise.
        let a_star: Option<[f64; M]> = self.a_star.map(|x| x.try_into().expect("4 n entries"));
        let t_star: Option<[f64; N]> = self.theta_star.map(|x| x.try_into().expect("n entries"));
        let u = *self.u;
        let scales = self.scales();
        let rows = a
            .chunks_exact_mut(M)
            .zip(theta.chunks_exact_mut(N))
            .zip(w.iter_mut())
            .zip(self.h_out.iter().zip(self.h));
        for (((ar, tr), wr), (&ho, &hr)) in rows {
            let ar: &mut [f64; M] = ar.try_into().expect("rows of M");
            let tr: &mut [f64; N] = tr.try_into().expect("rows of N");
            let stars = (
                a_star.as_ref().map(|x| &x[..]),
                t_star.as_ref().map(|x| &x[..]),
            );
            self.node::<TRUNC>((ar, tr, wr), (ho, hr), stars, &u, scales);
        }
    }

    /// The same pass for any joint count.
    fn run_dyn<const TRUNC: bool>(
        &self,
        n: usize,
        a: &mut [f64],
        theta: &mut [f64],
        w: &mut [[f64; 4]],
    ) {
        let scales = self.scales();
        let rows = a
            .chunks_exact_mut(4 * n)
            .zip(theta.chunks_exact_mut(n))
            .zip(w.iter_mut())
            .zip(self.h_out.iter().zip(self.h));
        for (((ar, tr), wr), (&ho, &hr)) in rows {
            let stars = (self.a_star, self.theta_star);
            self.node::<TRUNC>((ar, tr, wr), (ho, hr), stars, self.u, scales);
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::share_output;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A value of every magnitude the pass can meet: normal, tiny, subnormal, exactly 0.
    fn wild<R: Rng>(rng: &mut R) -> f64 {
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        match rng.random_range(0..10) {
            0 => 0.0,
            1 => sign * f64::from_bits(rng.random_range(1..1u64 << 52)), // subnormal
            2 => sign * 10f64.powi(-rng.random_range(290..308)),
            _ => sign * rng.random_range(1e-3..2.0),
        }
    }

    /// A neighbourhood value: 1, wide, tiny, subnormal or 0.
    fn wild_h<R: Rng>(rng: &mut R) -> f64 {
        match rng.random_range(0..6) {
            0 => 0.0,
            1 => f64::from_bits(rng.random_range(1..1u64 << 52)),
            2 => 10f64.powi(-rng.random_range(17..320)),
            3 => 1.0,
            _ => rng.random_range(0.0..1.0),
        }
    }

    /// The exact pass against the plain update of every neuron (eqs. 4 and 6 by `share_output`,
    /// the Kohonen step by `kohonen_step`): the same bits, on hostile values and for every joint
    /// count path (fixed 3, 5, 7 and the generic one).
    #[test]
    fn exact_pass_is_the_plain_update_to_the_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for n in [2, 3, 5, 7] {
            for round in 0..60 {
                let nodes = 40;
                let values = |len: usize, rng: &mut ChaCha8Rng| -> Vec<f64> {
                    (0..len)
                        .map(|_| {
                            let x = wild(rng);
                            if x == 0.0 { 0.0 } else { x } // no -0.0 (see `Pass`)
                        })
                        .collect()
                };
                let a = values(nodes * 4 * n, &mut rng);
                let theta = values(nodes * n, &mut rng);
                let w: Vec<[f64; 4]> = values(nodes * 4, &mut rng)
                    .chunks_exact(4)
                    .map(|c| c.try_into().unwrap())
                    .collect();
                let a_star: Vec<f64> = (0..4 * n).map(|_| rng.random_range(-3.0..3.0)).collect();
                let theta_star: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
                let h: Vec<f64> = (0..nodes).map(|_| wild_h(&mut rng)).collect();
                let h_out: Vec<f64> = (0..nodes).map(|_| wild_h(&mut rng)).collect();
                let u = [0.3, -0.01, 1e-3, rng.random_range(-1.0..1.0)];
                let (eps, eps_out) = (rng.random_range(0.01..1.0), rng.random_range(0.01..1.0));
                let share = round % 3 != 0;
                let pass = Pass {
                    a_star: share.then_some(&a_star[..]),
                    theta_star: (round % 4 != 1).then_some(&theta_star[..]),
                    eps_out,
                    h_out: &h_out,
                    eps,
                    h: &h,
                    u: &u,
                    cut_out: 0.0,
                    cut: 0.0,
                };
                let (mut a1, mut t1, mut w1) = (a.clone(), theta.clone(), w.clone());
                pass.run(n, &mut a1, &mut t1, &mut w1);
                let (mut a2, mut t2, mut w2) = (a, theta, w);
                if let Some(s) = pass.a_star {
                    share_output(&mut a2, s, eps_out, &h_out);
                }
                if let Some(s) = pass.theta_star {
                    share_output(&mut t2, s, eps_out, &h_out);
                }
                som_lattice::kohonen_step(&mut w2, &u, eps, &h);
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a1), bits(&a2), "A, {n} joints, round {round}");
                assert_eq!(bits(&t1), bits(&t2), "theta, {n} joints, round {round}");
                assert_eq!(
                    bits(w1.as_flattened()),
                    bits(w2.as_flattened()),
                    "w, {n} joints, round {round}"
                );
            }
        }
    }

    #[test]
    fn truncated_pass_skips_exactly_the_neurons_below_the_cutoff() {
        let (n, nodes) = (5, 6);
        let a: Vec<f64> = (0..nodes * 4 * n).map(|i| i as f64 * 0.01).collect();
        let theta: Vec<f64> = (0..nodes * n).map(|i| 1.0 - i as f64 * 0.01).collect();
        let w = vec![[0.5, -0.5, 0.25, 0.0]; nodes];
        let (a_star, theta_star) = (vec![1.0; 4 * n], vec![-1.0; n]);
        let h = [1.0, 0.5, 2e-3, 5e-4, 1e-9, 0.0];
        let h_out = [1.0, 0.1, 5e-4, 2e-3, 1e-9, 0.0];
        let u = [0.1, 0.2, 0.3, 0.4];
        let pass = Pass {
            a_star: Some(&a_star),
            theta_star: Some(&theta_star),
            eps_out: 0.5,
            h_out: &h_out,
            eps: 0.5,
            h: &h,
            u: &u,
            cut_out: 1e-3,
            cut: 1e-3,
        };
        let (mut a1, mut t1, mut w1) = (a.clone(), theta.clone(), w.clone());
        pass.run(n, &mut a1, &mut t1, &mut w1);
        for r in 0..nodes {
            let out_moved = a1[r * 4 * n..(r + 1) * 4 * n] != a[r * 4 * n..(r + 1) * 4 * n];
            let theta_moved = t1[r * n..(r + 1) * n] != theta[r * n..(r + 1) * n];
            assert_eq!(out_moved, h_out[r] >= 1e-3, "A of neuron {r}");
            assert_eq!(theta_moved, h_out[r] >= 1e-3, "theta of neuron {r}");
            assert_eq!(w1[r] != w[r], h[r] >= 1e-3, "w of neuron {r}");
        }
    }
}
