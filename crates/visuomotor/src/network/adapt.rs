//! Lifelong adaptation ([`crate::Adapt`]): the change detector's state, its step on each
//! learning trial, and the spreading of the winner's corrections during an episode.

use serde::{Deserialize, Serialize};
use world::clamp_into;

use super::{Network, TrialRecord, limits_of};
use crate::equations;
use crate::params::Adapt;
use crate::topology::Topology;

/// The detector's state, kept with the map so that a resumed run keeps its baseline and any
/// episode under way. Averages are of natural logarithms of the misses (learner units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Adaptation {
    /// The fast average of `ln |u - v_f|`.
    pub fast: f64,
    /// Its baseline (falls fast, rises slowly).
    pub baseline: f64,
    /// The fast average of `ln |u - w_s|`.
    pub inputs_fast: f64,
    /// Its slow baseline (not moved during an episode).
    pub inputs_baseline: f64,
    /// Whether an episode may begin (the ratio has been below `calm` since the last one, or
    /// since the detector started).
    pub armed: bool,
    /// Trials observed: until an average's time constant is reached it is the plain mean of
    /// the trials seen, and no episode begins before `baseline_fall` of them.
    pub seen: u64,
    /// The episode under way, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub episode: Option<Episode>,
    /// Episodes begun.
    pub episodes: u64,
    /// Learning trials run inside an episode.
    pub episode_trials: u64,
}

/// An adaptation episode under way.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Episode {
    /// The trial it began on.
    pub began: u64,
    /// The trial whose output rates it applies now.
    pub at: u64,
    /// Whether the input map's rates are re-opened too (the eyes changed).
    pub eyes: bool,
}

/// How far one trial's `ln` miss may stand from the baseline before it is clipped (a factor of
/// 10 either way): a single wild reach, or a miss of exactly 0 when the end effector's image
/// rounds to the target's pixel, must not move the averages by more than a real change would.
const CLIP: f64 = std::f64::consts::LN_10;

/// The rates of a trial in an episode: `(eps, sigma, eps', sigma')`.
pub(crate) type Rates = (f64, f64, f64, f64);

/// The logarithm of a miss, kept finite (a miss of exactly 0 would be `-inf`).
fn ln_miss(d: &[f64; 4], e: &[f64; 4]) -> f64 {
    let m2: f64 = (0..4).map(|k| (d[k] - e[k]) * (d[k] - e[k])).sum();
    0.5 * m2.max(f64::MIN_POSITIVE).ln()
}

impl Adaptation {
    /// Seeded by one trial's misses, which may lie far from the map's usual ones: the averages
    /// start as plain means and the detector is not armed before it has seen a calm ratio
    /// (one switched on for a map trained without it must not fire on its own cold start).
    fn new(ln_e: f64, ln_in: f64) -> Self {
        Self {
            fast: ln_e,
            baseline: ln_e,
            inputs_fast: ln_in,
            inputs_baseline: ln_in,
            armed: false,
            seen: 0,
            episode: None,
            episodes: 0,
            episode_trials: 0,
        }
    }

    /// One learning trial `t` of a schedule whose end is `t_max`, with the misses observed:
    /// the averages move, an episode begins, is held or anneals, or ends. The effective trials
    /// of the outputs' and the inputs' rates when an episode is under way.
    fn step(&mut self, p: &Adapt, t: u64, t_max: f64, ln_e: f64, ln_in: f64) -> Option<(u64, u64)> {
        let ln_e = ln_e.clamp(self.baseline - CLIP, self.baseline + CLIP);
        let ln_in = ln_in.clamp(self.inputs_baseline - CLIP, self.inputs_baseline + CLIP);
        self.seen += 1;
        // An exponential average of time constant `tau`, a plain mean while fewer trials are seen.
        let n = self.seen as f64;
        let rate = |tau: f64| 1.0 / tau.min(n);
        self.fast += (ln_e - self.fast) * rate(p.fast);
        let tau = if self.fast < self.baseline {
            p.baseline_fall
        } else {
            p.baseline_rise
        };
        self.baseline += (self.fast - self.baseline) * rate(tau);
        self.inputs_fast += (ln_in - self.inputs_fast) * rate(p.fast);
        let ratio = (self.fast - self.baseline).exp();
        let eyes = (self.inputs_fast - self.inputs_baseline).exp() > p.eyes;
        if self.episode.is_none() {
            self.inputs_baseline +=
                (self.inputs_fast - self.inputs_baseline) * rate(p.baseline_rise);
            if ratio < p.calm {
                self.armed = true;
            }
            let warm = self.seen as f64 >= p.baseline_fall;
            if self.armed && warm && t >= p.from && ratio > p.fire {
                self.armed = false;
                self.episodes += 1;
                self.episode = Some(Episode {
                    began: t,
                    at: p.reopen_at,
                    eyes: false,
                });
            }
        }
        let e = self.episode.as_mut()?;
        e.eyes |= eyes;
        let held = ratio >= p.calm && t - e.began < p.hold;
        if !held {
            e.at += p.anneal;
        }
        // Back where the real trial has the schedules (at their end they stay put).
        let real = (t as f64).min(t_max);
        if e.at as f64 >= real {
            self.episode = None;
            return None;
        }
        self.episode_trials += 1;
        let inputs = if e.eyes {
            (p.reopen_inputs_at + (e.at - p.reopen_at.min(e.at))).min(t)
        } else {
            t
        };
        Some((e.at, inputs))
    }
}

impl<T: Topology> Network<T> {
    /// The detector's step on a learning trial whose moves were all seen: the rates of the
    /// trial when it is in an episode (`None`: the schedules' own, and the fused pass).
    pub(super) fn adapt_step(&mut self, rec: &TrialRecord) -> Option<Rates> {
        let p = self.params.remedies.as_ref()?.adapt?;
        let ln_e = ln_miss(&rec.u, &rec.v_f);
        let ln_in = ln_miss(&rec.u, &self.w[rec.winner]);
        let state = self
            .adaptation
            .get_or_insert_with(|| Adaptation::new(ln_e, ln_in));
        let (out, inputs) = state.step(&p, rec.trial, self.params.t_max, ln_e, ln_in)?;
        let (eps, sigma, _, _) = self.params.rates(inputs);
        let (_, _, eps_out, sigma_out) = self.params.rates(out);
        Some((eps, sigma, eps_out, sigma_out))
    }

    /// The learning step of a trial in an episode, neuron by neuron: every neuron moves by the
    /// winner's corrections, `theta_r += eps' h'_rs (theta* - theta_s)` (clamped into the
    /// limits) and, when `A` is shared, `A_r += eps' h'_rs (A* - A_s)`; then the Kohonen step.
    /// `a_star` and `theta_star` are the winner's targets (`None`: skipped this trial).
    pub(super) fn spread_corrections(
        &mut self,
        rec: &TrialRecord,
        a_star: Option<&[f64]>,
        theta_star: Option<&[f64]>,
        (eps, sigma, eps_out, sigma_out): Rates,
    ) {
        let (s, n, m) = (rec.winner, self.joints, 4 * self.joints);
        let nodes = self.node_count();
        // The scratch's buffers, every entry written (the box pass leaves them untouched).
        let (mut h, mut h_out) = (
            std::mem::take(&mut self.scratch.h),
            std::mem::take(&mut self.scratch.h_out),
        );
        self.topology.neighbourhood(s, sigma_out, &mut h_out);
        self.topology.neighbourhood(s, sigma, &mut h);
        let correction = |star: &[f64], now: &[f64]| -> Vec<f64> {
            star.iter().zip(now).map(|(x, y)| x - y).collect()
        };
        let da = a_star
            .filter(|_| self.params.share_a)
            .map(|a| correction(a, &self.a[s * m..(s + 1) * m]));
        let dtheta = theta_star.map(|t| correction(t, &self.theta[s * n..(s + 1) * n]));
        for r in 0..nodes {
            if let Some(da) = &da {
                equations::step_by(&mut self.a[r * m..(r + 1) * m], da, eps_out * h_out[r]);
            }
            if let Some(dtheta) = &dtheta {
                let theta_r = &mut self.theta[r * n..(r + 1) * n];
                equations::step_by(theta_r, dtheta, eps_out * h_out[r]);
                clamp_into(theta_r, limits_of(&rec.limits));
            }
            equations::kohonen_move(&mut self.w[r], &rec.u, eps * h[r]);
        }
        (self.scratch.h, self.scratch.h_out) = (h, h_out);
        self.scratch.boxes.forget_floors();
        self.scratch.winners.refill(&self.w);
    }
}
