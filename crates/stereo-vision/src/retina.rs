//! Retinas of pixels: what a camera that answers in pixels makes of the ideal image of a point
//! (Gaussian pixel noise, then the centre of the pixel the point falls in), and a marker the arm
//! can hide, for a simulator that asks what real images do to a learner.

use glam::DVec3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The cameras' retinas as pixels, for both cameras: `[cameras.retina]` in a config.
///
/// A camera sees the point at `(u, v)` (retina units, the pinhole image) as the centre of the
/// pixel that `(u, v) + noise` falls in: pixels are square, `pixels` of them across the retina's
/// full width (`2 * retina_half_size[0]`), the grid starting at the retina's edge; the noise is
/// `N(0, noise_px^2)` pixels on each coordinate, independently. With `marker_radius` the end
/// effector is a sphere of that radius that a link of the arm hides from a camera when it
/// passes within that distance of the line of sight in front of it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Retina {
    /// Pixels across a retina's full width, at least 2.
    pub pixels: u32,
    /// The standard deviation of the noise on every image coordinate, pixels; finite, `>= 0`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub noise_px: f64,
    /// The radius of the end effector's marker, metres (finite, `> 0`): the arm hides it from a
    /// camera when a link passes in front of it within this distance. Absent: nothing hides it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marker_radius: Option<f64>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Retina {
    /// Checks the values: an error names the field (under `cameras.retina`) and what is
    /// accepted.
    pub fn validate(&self) -> Result<(), (String, String)> {
        if self.pixels < 2 {
            return Err((
                "cameras.retina.pixels".into(),
                format!("expected at least 2 pixels across, got {}", self.pixels),
            ));
        }
        if !(self.noise_px.is_finite() && self.noise_px >= 0.0) {
            return Err((
                "cameras.retina.noise_px".into(),
                format!(
                    "expected a finite number >= 0 (pixels), got {}",
                    self.noise_px
                ),
            ));
        }
        if let Some(r) = self.marker_radius
            && !(r.is_finite() && r > 0.0)
        {
            return Err((
                "cameras.retina.marker_radius".into(),
                format!("expected a finite number > 0 (metres), got {r}"),
            ));
        }
        Ok(())
    }

    /// The side of a pixel of a retina of half width `half_width`, retina units.
    pub fn pixel(&self, half_width: f64) -> f64 {
        2.0 * half_width / f64::from(self.pixels)
    }

    /// What a retina of half size `half` (retina units) makes of the ideal image `uv`: two
    /// standard normals from `rng` (always, so that the stream advances alike), scaled to
    /// `noise_px`, then the centre of the pixel the point falls in, kept on the retina.
    pub fn observe(&self, uv: [f64; 2], half: [f64; 2], rng: &mut dyn Rng) -> [f64; 2] {
        let px = self.pixel(half[0]);
        std::array::from_fn(|k| {
            let z: f64 = StandardNormal.sample(rng);
            let x = uv[k] + self.noise_px * px * z;
            // Pixel `i` covers [-h + i px, -h + (i + 1) px); the last one takes the edge.
            let cells = (2.0 * half[k] / px).round().max(1.0);
            let i = ((x + half[k]) / px).floor().clamp(0.0, cells - 1.0);
            -half[k] + (i + 0.5) * px
        })
    }
}

/// Whether the segments of the polyline `chain` hide a sphere of radius `radius` at `point` from
/// an eye at `eye`: the part of some segment outside the sphere comes within `radius` of the
/// line of sight from the eye to the front of the sphere (its part nearer the eye than
/// `|point - eye| - radius`). A link is thus as thick as the marker and hides it when it passes
/// over its image's centre in front of it; the link that carries the marker hides it when it
/// points within about 45-60 degrees of the eye.
pub fn hidden_from(eye: DVec3, point: DVec3, radius: f64, chain: &[DVec3]) -> bool {
    let to = point - eye;
    let d = to.length();
    if d <= radius {
        return false;
    }
    let front = eye + to * ((d - radius) / d);
    chain.windows(2).any(|s| {
        outside(s[0], s[1], point, radius)
            .is_some_and(|(a, b)| segment_distance(eye, front, a, b) < radius)
    })
}

/// The part of the segment `a b` outside the sphere of `radius` about `c`, when it is one
/// piece and not empty (a link reaching into the marker ends where it meets it).
fn outside(a: DVec3, b: DVec3, c: DVec3, radius: f64) -> Option<(DVec3, DVec3)> {
    let inside = |p: DVec3| (p - c).length() < radius;
    let d = b - a;
    // Where the segment meets the sphere: |a + t d - c| = radius.
    let meet = |from_a: bool| {
        let (qa, qb, qc) = (
            d.dot(d),
            2.0 * d.dot(a - c),
            (a - c).length_squared() - radius * radius,
        );
        let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
        let t = if from_a {
            (-qb - disc) / (2.0 * qa)
        } else {
            (-qb + disc) / (2.0 * qa)
        };
        a + d * t.clamp(0.0, 1.0)
    };
    match (inside(a), inside(b)) {
        (true, true) => None,
        (false, false) => Some((a, b)),
        (false, true) => Some((a, meet(true))),
        (true, false) => Some((meet(false), b)),
    }
}

/// The distance between the segments `p1 q1` and `p2 q2` (Ericson, Real-Time Collision
/// Detection, 5.1.9).
fn segment_distance(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    const EPS: f64 = 1e-18;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > EPS {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn without_noise_a_point_goes_to_its_pixels_centre() {
        let r = Retina {
            pixels: 640,
            noise_px: 0.0,
            marker_radius: None,
        };
        let half = [0.6, 0.45];
        let px = r.pixel(0.6);
        assert_eq!(px, 1.2 / 640.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        // The retina's centre is a pixel corner: its pixel's centre is half a pixel up-right.
        let c = r.observe([1e-9, 1e-9], half, &mut rng);
        assert!((c[0] - 0.5 * px).abs() < 1e-15 && (c[1] - 0.5 * px).abs() < 1e-15);
        // The edges stay on the retina.
        let e = r.observe([0.6, -0.45], half, &mut rng);
        assert!((e[0] - (0.6 - 0.5 * px)).abs() < 1e-12);
        assert!((e[1] - (-0.45 + 0.5 * px)).abs() < 1e-12);
        // Every observation is within half a pixel of the point.
        for k in 0..1000 {
            let uv = [0.5 * (k as f64 / 1000.0) - 0.25, 0.0008 * k as f64 - 0.4];
            let o = r.observe(uv, half, &mut rng);
            assert!((o[0] - uv[0]).abs() <= 0.5 * px + 1e-15);
            assert!((o[1] - uv[1]).abs() <= 0.5 * px + 1e-15);
        }
    }

    #[test]
    fn the_noise_has_its_standard_deviation_in_pixels() {
        let r = Retina {
            pixels: 100,
            noise_px: 3.0,
            marker_radius: None,
        };
        let px = r.pixel(1.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let n = 20_000;
        let mut sq = 0.0;
        for _ in 0..n {
            let o = r.observe([0.0, 0.0], [1.0, 1.0], &mut rng);
            sq += (o[0] / px) * (o[0] / px);
        }
        // sqrt(3^2 + 1/12): the noise and the rounding (uniform over a pixel).
        let rms = (sq / n as f64).sqrt();
        assert!((rms - (9.0f64 + 1.0 / 12.0).sqrt()).abs() < 0.06, "{rms}");
    }

    #[test]
    fn a_link_in_front_hides_the_marker_and_one_behind_does_not() {
        let eye = DVec3::new(2.0, 0.0, 0.0);
        let marker = DVec3::ZERO;
        let r = 0.01;
        // A link crossing the line of sight halfway, 5 mm from it.
        let across = [DVec3::new(1.0, -0.5, 0.005), DVec3::new(1.0, 0.5, 0.005)];
        assert!(hidden_from(eye, marker, r, &across));
        // The same 2 cm from it, or behind the marker: nothing hidden.
        let aside = [DVec3::new(1.0, -0.5, 0.02), DVec3::new(1.0, 0.5, 0.02)];
        assert!(!hidden_from(eye, marker, r, &aside));
        let behind = [DVec3::new(-0.3, -0.5, 0.0), DVec3::new(-0.3, 0.5, 0.0)];
        assert!(!hidden_from(eye, marker, r, &behind));
        // The last link, ending at the marker: pointing away from the eye or across the line of
        // sight it hides nothing; pointing at the eye (within its radius of the line) it does.
        let away = [DVec3::new(-0.2, 0.0, 0.0), marker];
        assert!(!hidden_from(eye, marker, r, &away));
        let sideways = [DVec3::new(0.05, 0.2, 0.0), marker];
        assert!(!hidden_from(eye, marker, r, &sideways));
        let toward = [DVec3::new(0.2, 0.001, 0.0), marker];
        assert!(hidden_from(eye, marker, r, &toward));
    }

    #[test]
    fn segment_distance_by_hand() {
        let d = segment_distance(
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.5, 1.0, -1.0),
            DVec3::new(0.5, 1.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-15);
        // Parallel segments.
        let d = segment_distance(
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(2.0, 3.0, 4.0),
            DVec3::new(3.0, 3.0, 4.0),
        );
        assert!((d - (1.0f64 + 9.0 + 16.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn bad_values_name_the_field() {
        let bad = Retina {
            pixels: 640,
            noise_px: -1.0,
            marker_radius: None,
        };
        assert_eq!(bad.validate().unwrap_err().0, "cameras.retina.noise_px");
        let bad = Retina { pixels: 1, ..bad };
        assert_eq!(bad.validate().unwrap_err().0, "cameras.retina.pixels");
        let bad = Retina {
            pixels: 640,
            noise_px: 0.0,
            marker_radius: Some(0.0),
        };
        assert_eq!(
            bad.validate().unwrap_err().0,
            "cameras.retina.marker_radius"
        );
    }
}
