//! The plain reference of [`Network::learn`], for the tests: the same trial with fresh buffers,
//! and eqs. (4), (6) and the Kohonen step applied neuron by neuron by
//! [`equations::share_output`] and [`som_lattice::kohonen_step`], with none of the fused pass's
//! skipping of neurons that cannot change.

use glam::DVec3;

use super::{Network, Skip, TrialRecord};
use crate::equations::{self, sub4};
use crate::topology::Topology;
use crate::world::{Arm, Eyes};

impl<T: Topology> Network<T> {
    /// [`Network::learn`], plainly. In the truncated mode a neuron skips eqs. (4) and (6) when
    /// `h'_rs < cutoff` and the Kohonen step when `h_rs < cutoff`: that is what the mode is (see
    /// [`crate::Neighbourhood::Truncated`]), and what the fused pass does.
    pub(super) fn learn_reference<A: Arm + ?Sized, E: Eyes + ?Sized>(
        &mut self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        rec: &mut TrialRecord,
    ) -> Result<(), Skip> {
        let moved = self.reach(arm, eyes, target, rec);
        self.stats.trials += 1;
        if let Err(skip) = moved {
            self.stats.count(skip);
            return Err(skip);
        }
        let p = self.params.clone();
        let (eps, sigma, eps_out, sigma_out) = p.rates(rec.trial);
        let (s, n, m, nodes) = (rec.winner, self.joints, 4 * self.joints, self.node_count());
        let (mut h, mut h_out) = (vec![0.0; nodes], vec![0.0; nodes]);
        self.topology.neighbourhood(s, sigma_out, &mut h_out);
        self.topology.neighbourhood(s, sigma, &mut h);
        let w_s = self.w[s];
        let dv = sub4(&rec.v_f, &rec.v_i);

        // Eq. (3).
        let residual = equations::jacobian_residual(p.rule, &rec.u, &rec.v_f, &w_s, &dv);
        let mut a_star = vec![0.0; m];
        let has_a_star =
            equations::jacobian_update(self.a(s), &residual, &dv, p.dv_min, &mut a_star);
        // Eq. (4): the winner alone, or (with sharing) every neuron below; `a_new` for eq. (5).
        let mut a_new = self.a(s).to_vec();
        if has_a_star {
            let g = if p.share_a {
                eps_out * h_out[s]
            } else {
                eps_out
            };
            equations::step_toward(&mut a_new, &a_star, g);
            if !p.share_a {
                self.a[s * m..(s + 1) * m].copy_from_slice(&a_new);
            }
        } else {
            rec.a_update_skipped = true;
            self.stats.a_updates_skipped += 1;
        }
        // Eq. (5).
        let e = equations::posture_error(p.rule, p.eq5, &rec.u, &rec.v_i, &rec.v_f, &w_s);
        let mut theta_star = vec![0.0; n];
        let has_theta_star = equations::posture_target(self.theta(s), &a_new, &e, &mut theta_star);
        if !has_theta_star {
            self.stats.theta_updates_skipped += 1;
        }

        // Eqs. (4) and (6) and the Kohonen step, neuron by neuron.
        let cut = p.neighbourhood.cutoff();
        for r in 0..nodes {
            if h_out[r] >= cut {
                let h_r = [h_out[r]];
                if has_a_star && p.share_a {
                    let a_r = &mut self.a[r * m..(r + 1) * m];
                    equations::share_output(a_r, &a_star, eps_out, &h_r);
                }
                if has_theta_star {
                    let theta_r = &mut self.theta[r * n..(r + 1) * n];
                    equations::share_output(theta_r, &theta_star, eps_out, &h_r);
                }
            }
            if h[r] >= cut {
                let w_r = std::slice::from_mut(&mut self.w[r]);
                som_lattice::kohonen_step(w_r, &rec.u, eps, &[h[r]]);
            }
        }
        Ok(())
    }
}
