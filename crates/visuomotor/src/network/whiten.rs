//! A map that whitens its images ([`crate::Remedies::whiten`]): the transform it sees through,
//! and re-expressing the map when the transform changes.

use super::{Network, Scratch};
use crate::VisuomotorError;
use crate::params::LearningParams;
use crate::topology::Topology;
use crate::whitening::{IDENTITY, Whitening};

impl<T: Topology> Network<T> {
    /// The whitening the learner sees its images through (`None`: raw retina coordinates).
    pub fn whitening(&self) -> Option<&Whitening> {
        self.whitening.as_ref()
    }

    /// `w_s` in the world's image units (what the cameras would see: [`Whitening::to_retina`]
    /// of it for a whitening map, times the image scale).
    pub fn w_in_retina(&self, s: usize) -> [f64; 4] {
        let w = match &self.whitening {
            Some(t) => t.to_retina(self.w(s)),
            None => *self.w(s),
        };
        let scale = self.image_scale;
        if scale == 1.0 {
            w
        } else {
            w.map(|x| x * scale)
        }
    }

    /// Replaces the whitening transform of a map that learns with whitening by `by` (estimated
    /// from other images, say), re-expressing the map in its coordinates: `w' = T' (T^-1 w + m -
    /// m')` and `A' = A T T'^-1`. Eqs. (1), (5), (6) and the Kohonen step are covariant, so the
    /// map reaches the same postures but for the winner search, which is measured in the new
    /// coordinates.
    ///
    /// # Errors
    /// When the params do not ask for whitening ([`crate::Remedies::whiten`]).
    pub fn rewhiten(&mut self, by: Whitening) -> Result<(), VisuomotorError> {
        if !self.params.whitens() {
            return Err(VisuomotorError::Invalid {
                field: "learning.remedies.whiten".into(),
                expected: "true for a map to be re-whitened".into(),
                got: "false".into(),
            });
        }
        self.re_express(Some(by));
        Ok(())
    }

    /// The spreads this map whitens its images to ([`Whitening::lattice_spreads`]).
    pub(super) fn spreads(&self) -> [f64; 3] {
        spreads_of(&self.topology)
    }

    /// Re-expresses `w` and `A` in the coordinates of `by` (`None`: the retina's).
    pub(super) fn re_express(&mut self, by: Option<Whitening>) {
        let n = self.joints;
        for u in &mut self.w {
            let x = self.whitening.as_ref().map_or(*u, |t| t.to_retina(u));
            *u = by.as_ref().map_or(x, |t| t.apply(&x));
        }
        // A difference e seen as T_old e_raw before is T_new e_raw now, so the same fine move
        // dtheta = A_old T_old T_new^-1 (T_new e_raw): A_new = A_old M, M = T_old T_new^-1.
        let id = IDENTITY;
        let t_old = self.whitening.as_ref().map_or(&id, Whitening::matrix);
        let t_new_inv = by.as_ref().map_or(&id, Whitening::inverse);
        let m: [[f64; 4]; 4] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..4).map(|k| t_old[i][k] * t_new_inv[k][j]).sum())
        });
        for row in self.a.chunks_exact_mut(4) {
            let r = [row[0], row[1], row[2], row[3]];
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..4).map(|k| r[k] * m[k][j]).sum();
            }
        }
        self.whitening = by;
        // The fused pass's bounds on the state no longer hold: start them afresh.
        self.scratch = Scratch::new(&self.w, n);
    }

    /// Brings the map into the coordinates `params` ask for: switching whitening on estimates
    /// the transform from the map's `w`, switching it off goes back to retina coordinates.
    pub(super) fn whiten_for(&mut self, params: &LearningParams) -> Result<(), VisuomotorError> {
        match (params.whitens(), self.whitening.is_some()) {
            (true, false) => {
                let by = Whitening::estimate(&self.w, self.spreads())?;
                self.re_express(Some(by));
            }
            (false, true) => self.re_express(None),
            _ => {}
        }
        Ok(())
    }
}

/// The spreads a map on `topology` whitens its images to: its lattice's sides, or equal ones.
pub(super) fn spreads_of<T: Topology>(topology: &T) -> [f64; 3] {
    topology
        .lattice()
        .map_or([1.0; 3], |l| Whitening::lattice_spreads(l.shape()))
}
