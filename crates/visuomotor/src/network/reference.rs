//! The plain reference of [`Network::learn`], for the tests: the same trial with fresh buffers,
//! and eqs. (4), (6) and the Kohonen step applied neuron by neuron by
//! [`equations::share_output`] and [`som_lattice::kohonen_step`], with none of the fused pass's
//! skipping of neurons that cannot change. Joint limits by the rule of [`Network::learn`]: every
//! executed posture clamped, eq. (3) for the move executed when a clamp cut it, `theta*` clamped.

use world::{Image, World, clamp_into};

use super::{Network, Skip, TrialRecord, add_normals, remedy_rng};
use crate::equations::{self, sub4};
use crate::params::{ActiveRemedies, Rule};
use crate::topology::Topology;

/// A move through `world`, seen as the map sees (a simulated world of the tests never fails).
fn see<T: Topology, W: World>(net: &Network<T>, world: &mut W, posture: &[f64]) -> Option<Image> {
    let Ok(v) = world.move_to(posture) else {
        panic!("a test world never fails")
    };
    v.map(|v| net.as_seen(&v))
}

impl<T: Topology> Network<T> {
    /// [`Network::learn`], plainly. In the truncated mode a neuron skips eqs. (4) and (6) when
    /// `h'_rs < cutoff` and the Kohonen step when `h_rs < cutoff`: that is what the mode is (see
    /// [`crate::Neighbourhood::Truncated`]), and what the fused pass does.
    pub(super) fn learn_reference<W: World>(
        &mut self,
        world: &mut W,
        u: Option<Image>,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        let active = self
            .params
            .remedies
            .as_ref()
            .and_then(|r| r.at(self.stats.trials));
        let (mut dtheta, mut dtheta_probe) = (Vec::new(), Vec::new());
        let moved = self.moves_reference(
            world,
            u,
            rec,
            active.as_ref(),
            &mut dtheta,
            &mut dtheta_probe,
        );
        self.count_reference(rec, moved)?;
        let p = self.params.clone();
        let episode = self.adapt_step(rec);
        let (eps, sigma, eps_out, sigma_out) = episode.unwrap_or_else(|| p.rates(rec.trial));
        let (s, n, nodes) = (rec.winner, self.joints, self.node_count());
        let (mut h, mut h_out) = (vec![0.0; nodes], vec![0.0; nodes]);
        self.topology.neighbourhood(s, sigma_out, &mut h_out);
        self.topology.neighbourhood(s, sigma, &mut h);
        let w_s = self.w[s];
        let dv = sub4(&rec.v_f, &rec.v_i);

        let (a_star, has_a_star) =
            self.jacobian_target_reference(rec, active.as_ref(), (&dtheta, &dtheta_probe), &dv);
        let g = if p.share_a {
            eps_out * h_out[s]
        } else {
            eps_out
        };
        let a_new = self.winner_jacobian_reference(rec, has_a_star.then_some(&a_star[..]), g);
        // Eq. (5).
        let e = equations::posture_error(p.rule, p.eq5, &rec.u, &rec.v_i, &rec.v_f, &w_s);
        let mut theta_star = vec![0.0; n];
        let has_theta_star = equations::posture_target(self.theta(s), &a_new, &e, &mut theta_star);
        clamp_into(&mut theta_star, world.joint_limits());
        if !has_theta_star {
            self.stats.theta_updates_skipped += 1;
        }

        if episode.is_some() {
            let a_star = (has_a_star && p.share_a).then_some(&a_star[..]);
            let theta_star = has_theta_star.then_some(&theta_star[..]);
            let limits = world.joint_limits();
            self.spread_reference(
                rec,
                (&h, &h_out),
                (eps, eps_out),
                a_star,
                theta_star,
                limits,
            );
        } else {
            self.share_reference(
                rec,
                (&h, &h_out),
                (eps, eps_out),
                (&a_star, has_a_star),
                (&theta_star, has_theta_star),
            );
        }
        self.scratch.winners = super::fused::Winners::new(&self.w);
        Ok(())
    }
}

impl<T: Topology> Network<T> {
    /// Eq. (4) for the winner with gain `g` toward `a_star` (`None`: skipped, and counted):
    /// written into the map when `A` is not shared (with sharing every neuron moves later).
    /// The winner's new `A` for eq. (5).
    fn winner_jacobian_reference(
        &mut self,
        rec: &mut TrialRecord,
        a_star: Option<&[f64]>,
        g: f64,
    ) -> Vec<f64> {
        let (s, m) = (rec.winner, 4 * self.joints);
        let mut a_new = self.a(s).to_vec();
        let Some(a_star) = a_star else {
            rec.a_update_skipped = true;
            self.stats.a_updates_skipped += 1;
            return a_new;
        };
        equations::step_toward(&mut a_new, a_star, g);
        if !self.params.share_a {
            self.a[s * m..(s + 1) * m].copy_from_slice(&a_new);
        }
        a_new
    }

    /// The trial's counters: the trial, its probe, and its skip (returned).
    fn count_reference(&mut self, rec: &TrialRecord, moved: Result<(), Skip>) -> Result<(), Skip> {
        self.stats.trials += 1;
        if rec.probed {
            self.stats.probe_moves += 1;
            if rec.v_probe.is_none() {
                self.stats.unseen_probe += 1;
            }
        }
        moved.inspect_err(|&skip| self.stats.count(skip))
    }

    /// An adaptation episode's step, neuron by neuron: the winner's corrections toward `A*` and
    /// `theta*` (`None`: none this trial) spread with `eps' h'`, then the Kohonen step.
    fn spread_reference(
        &mut self,
        rec: &TrialRecord,
        (h, h_out): (&[f64], &[f64]),
        (eps, eps_out): (f64, f64),
        a_star: Option<&[f64]>,
        theta_star: Option<&[f64]>,
        limits: Option<&[[f64; 2]]>,
    ) {
        let (s, n, m) = (rec.winner, self.joints, 4 * self.joints);
        let a_s = self.a(s).to_vec();
        let theta_s = self.theta(s).to_vec();
        for r in 0..self.node_count() {
            let g = eps_out * h_out[r];
            if let Some(a_star) = a_star {
                for (k, x) in self.a[r * m..(r + 1) * m].iter_mut().enumerate() {
                    *x += g * (a_star[k] - a_s[k]);
                }
            }
            if let Some(theta_star) = theta_star {
                let theta_r = &mut self.theta[r * n..(r + 1) * n];
                for (k, x) in theta_r.iter_mut().enumerate() {
                    *x += g * (theta_star[k] - theta_s[k]);
                }
                clamp_into(theta_r, limits);
            }
            equations::kohonen_move(&mut self.w[r], &rec.u, eps * h[r]);
        }
    }

    /// Eq. (3)'s `A*` for the winner, and whether there is one: with remedies, for the executed
    /// move (the probe's when it probed); for a clamped move, for the move executed.
    fn jacobian_target_reference(
        &self,
        rec: &TrialRecord,
        active: Option<&ActiveRemedies>,
        (dtheta, dtheta_probe): (&[f64], &[f64]),
        dv: &[f64; 4],
    ) -> (Vec<f64>, bool) {
        let (p, s, n, m) = (&self.params, rec.winner, self.joints, 4 * self.joints);
        let w_s = self.w[s];
        let mut a_star = vec![0.0; m];
        let has_a_star = if let Some(act) = active {
            if !rec.probed {
                equations::jacobian_update_executed(
                    self.a(s),
                    dtheta,
                    dv,
                    act.step,
                    act.damping,
                    p.dv_min,
                    &mut a_star,
                )
            } else if let Some(v_p) = rec.v_probe {
                let dv_p = sub4(&v_p, &rec.v_f);
                equations::jacobian_update_executed(
                    self.a(s),
                    dtheta_probe,
                    &dv_p,
                    act.step,
                    act.damping,
                    p.dv_min,
                    &mut a_star,
                )
            } else {
                false
            }
        } else if rec.clamped {
            let executed: Vec<f64> = (0..n)
                .map(|j| rec.theta_fine[j] - rec.theta_gross[j])
                .collect();
            equations::jacobian_update_executed(
                self.a(s),
                &executed,
                dv,
                1.0,
                0.0,
                p.dv_min,
                &mut a_star,
            )
        } else {
            let residual = equations::jacobian_residual(p.rule, &rec.u, &rec.v_f, &w_s, dv);
            equations::jacobian_update(self.a(s), &residual, dv, p.dv_min, &mut a_star)
        };
        (a_star, has_a_star)
    }

    /// Eqs. (4) and (6) and the Kohonen step, neuron by neuron.
    fn share_reference(
        &mut self,
        rec: &TrialRecord,
        (h, h_out): (&[f64], &[f64]),
        (eps, eps_out): (f64, f64),
        (a_star, has_a_star): (&[f64], bool),
        (theta_star, has_theta_star): (&[f64], bool),
    ) {
        let (n, m) = (self.joints, 4 * self.joints);
        let p = &self.params;
        let cut = p.neighbourhood.cutoff();
        let share_a = p.share_a;
        for r in 0..self.node_count() {
            if h_out[r] >= cut {
                let h_r = [h_out[r]];
                if has_a_star && share_a {
                    let a_r = &mut self.a[r * m..(r + 1) * m];
                    equations::share_output(a_r, a_star, eps_out, &h_r);
                }
                if has_theta_star {
                    let theta_r = &mut self.theta[r * n..(r + 1) * n];
                    equations::share_output(theta_r, theta_star, eps_out, &h_r);
                }
            }
            if h[r] >= cut {
                let w_r = std::slice::from_mut(&mut self.w[r]);
                som_lattice::kohonen_step(w_r, &rec.u, eps, &[h[r]]);
            }
        }
    }

    /// The moves of a trial, plainly: the gross move (clamped into the joint limits), eq. (1)'s
    /// fine move, with remedies in force its `dtheta` clamped by the trust region plus
    /// exploration noise, clamped into the limits; then the probe (likewise). The executed moves
    /// are returned in `dtheta` and `dtheta_probe`.
    fn moves_reference<W: World>(
        &mut self,
        world: &mut W,
        u: Option<Image>,
        rec: &mut TrialRecord,
        act: Option<&ActiveRemedies>,
        dtheta: &mut Vec<f64>,
        dtheta_probe: &mut Vec<f64>,
    ) -> Result<(), Skip> {
        let n = self.joints;
        let limits = world.joint_limits().map(<[_]>::to_vec);
        rec.limits = limits.clone().unwrap_or_default();
        rec.trial = self.stats.trials;
        rec.a_update_skipped = false;
        rec.probed = false;
        rec.v_probe = None;
        rec.clamped = false;
        rec.u = self.as_seen(&u.ok_or(Skip::TargetUnseen)?);
        rec.winner = self.winner(&rec.u);
        let s = rec.winner;
        rec.theta_gross = self.theta(s).to_vec();
        clamp_into(&mut rec.theta_gross, limits.as_deref());
        let Some(v_i) = see(self, world, &rec.theta_gross) else {
            rec.theta_fine = rec.theta_gross.clone();
            return Err(Skip::GrossUnseen);
        };
        rec.v_i = v_i;
        let a_s = self.a(s).to_vec();
        let from = if self.params.rule == Rule::New {
            rec.v_i
        } else {
            self.w[s]
        };
        *dtheta = vec![0.0; n];
        equations::fine_move(&a_s, &rec.u, &from, dtheta);
        let mut rng = act.map(|act| remedy_rng(act.seed, rec.trial));
        if let (Some(act), Some(rng)) = (act, &mut rng) {
            if let Some(max) = act.max_fine_move {
                equations::trust_region(dtheta, max);
            }
            if let Some(sigma) = act.explore {
                add_normals(rng, sigma, dtheta);
            }
        }
        rec.theta_fine = (0..n).map(|j| rec.theta_gross[j] + dtheta[j]).collect();
        if clamp_into(&mut rec.theta_fine, limits.as_deref()) {
            rec.clamped = true;
            *dtheta = (0..n)
                .map(|j| rec.theta_fine[j] - rec.theta_gross[j])
                .collect();
        }
        rec.v_f = see(self, world, &rec.theta_fine).ok_or(Skip::FineUnseen)?;
        if let (Some(sigma), Some(rng)) = (act.and_then(|a| a.probe), &mut rng) {
            rec.probed = true;
            *dtheta_probe = vec![0.0; n];
            equations::fine_move(&a_s, &rec.u, &rec.v_f, dtheta_probe);
            if sigma > 0.0 {
                add_normals(rng, sigma, dtheta_probe);
            }
            rec.theta_probe = (0..n)
                .map(|j| rec.theta_fine[j] + dtheta_probe[j])
                .collect();
            if clamp_into(&mut rec.theta_probe, limits.as_deref()) {
                rec.clamped = true;
                *dtheta_probe = (0..n)
                    .map(|j| rec.theta_probe[j] - rec.theta_fine[j])
                    .collect();
            }
            rec.v_probe = see(self, world, &rec.theta_probe);
        }
        Ok(())
    }
}
