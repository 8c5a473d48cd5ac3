//! Whitening of the retinal input: the learner sees `u' = T (u - m)` in place of the eyes' `u`,
//! with `T` and `m` estimated from images alone (no camera model), so that the three directions
//! of the 3-D image manifold have the spreads of the lattice's proportions.
//!
//! Two cameras close together see depth as a thin direction of the 4-D input (18 times thinner
//! than the widest with a 0.3 m baseline, 6 times with the default 0.9 m): the Euclidean winner
//! search hardly tells depths apart, and eq. (3), which updates `A_s` along `dv` only, corrects
//! the depth column of `A_s` at a rate of the square of that ratio while its damping hides it.
//! In whitened coordinates the winner search, eq. (3), its damping and the corrections'
//! progress test see depth at the scale of the other directions. Eqs. (1), (5), (6) and the
//! Kohonen step are covariant under the change of coordinates (a map re-expressed in them
//! reaches the same postures); only the winner search and eq. (3)'s metric change, which is the
//! point.

use serde::{Deserialize, Serialize};

use crate::VisuomotorError;

type Mat4 = [[f64; 4]; 4];

/// A whitening transform `u' = T (u - m)` of the retinal input, with its inverse.
///
/// [`Whitening::estimate`] makes one from images and the spreads wanted for the three
/// directions of the image manifold (a map gives the sorted sides of its lattice,
/// [`Whitening::lattice_spreads`], so that its lattice fits the whitened images as a box fits
/// its own proportions): `T = V diag(g) V^T` from the eigenvectors `V` and eigenvalues
/// `lambda_1 >= ... >= lambda_4` of their covariance, with gains `g_i = c_i / sqrt(lambda_i)`
/// for `i <= 3`, `c_i` proportional to the spreads and `c_1^2 + c_2^2 + c_3^2 = lambda_1 +
/// lambda_2 + lambda_3` (the total variance is kept, so that values in retina units, the
/// damping of eq. (3) and the initial scale of `A`, keep their size), and `g_4 = g_3`: the
/// fourth direction, off the manifold (two images of one point obey the epipolar constraint),
/// keeps its ratio to the third rather than a blow-up of its curvature. `T` is symmetric: the
/// whitened coordinates stay as close to the two cameras' as the new spreads allow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "WhiteningFile", into = "WhiteningFile")]
pub struct Whitening {
    matrix: Mat4,
    mean: [f64; 4],
    inverse: Mat4,
}

/// The stored form: `T` (row-major rows) and `m`; the inverse is recomputed on load.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WhiteningFile {
    matrix: Mat4,
    mean: [f64; 4],
}

impl From<Whitening> for WhiteningFile {
    fn from(w: Whitening) -> Self {
        Self {
            matrix: w.matrix,
            mean: w.mean,
        }
    }
}

impl TryFrom<WhiteningFile> for Whitening {
    type Error = VisuomotorError;
    fn try_from(f: WhiteningFile) -> Result<Self, Self::Error> {
        Whitening::new(f.matrix, f.mean)
    }
}

impl Whitening {
    /// The transform `u' = matrix (u - mean)`; `matrix` must be finite and invertible.
    pub fn new(matrix: Mat4, mean: [f64; 4]) -> Result<Self, VisuomotorError> {
        let invalid = |field: &str, expected: &str, got: String| VisuomotorError::Invalid {
            field: format!("whitening.{field}"),
            expected: expected.into(),
            got,
        };
        if let Some(x) = matrix.as_flattened().iter().find(|x| !x.is_finite()) {
            return Err(invalid("matrix", "finite numbers", x.to_string()));
        }
        if let Some(x) = mean.iter().find(|x| !x.is_finite()) {
            return Err(invalid("mean", "finite numbers", x.to_string()));
        }
        let inverse = invert(&matrix).ok_or_else(|| {
            invalid(
                "matrix",
                "an invertible 4 x 4 matrix",
                format!("{matrix:?}"),
            )
        })?;
        Ok(Self {
            matrix,
            mean,
            inverse,
        })
    }

    /// The whitening of `images` (at least four, spanning three dimensions) to the standard
    /// deviations `spreads` (widest first, up to a common factor), as the type's documentation
    /// says.
    ///
    /// # Errors
    /// When there are fewer than four images, a number is not finite, the images do not span
    /// three dimensions (the third eigenvalue is not above `1e-12` of the first), or a spread
    /// is not finite and positive.
    pub fn estimate(images: &[[f64; 4]], spreads: [f64; 3]) -> Result<Self, VisuomotorError> {
        let invalid = |expected: &str, got: String| VisuomotorError::Invalid {
            field: "whitening".into(),
            expected: expected.into(),
            got,
        };
        if !spreads.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(invalid(
                "spreads that are finite and > 0",
                format!("{spreads:?}"),
            ));
        }
        if images.len() < 4 {
            return Err(invalid(
                "at least 4 images to estimate from",
                images.len().to_string(),
            ));
        }
        let n = images.len() as f64;
        let mut mean = [0.0; 4];
        for u in images {
            for (m, x) in mean.iter_mut().zip(u) {
                *m += x;
            }
        }
        mean = mean.map(|m| m / n);
        let mut cov = [[0.0; 4]; 4];
        for u in images {
            let d: [f64; 4] = std::array::from_fn(|k| u[k] - mean[k]);
            for (i, row) in cov.iter_mut().enumerate() {
                for (j, c) in row.iter_mut().enumerate() {
                    *c += d[i] * d[j];
                }
            }
        }
        for row in &mut cov {
            for c in row.iter_mut() {
                *c /= n;
            }
        }
        let (lambda, v) = symmetric_eigen(&cov);
        let spans_three = lambda.iter().all(|l| l.is_finite()) && lambda[2] > 1e-12 * lambda[0];
        if !spans_three {
            return Err(invalid(
                "images spanning three dimensions (covariance eigenvalues > 0)",
                format!("eigenvalues {lambda:?}"),
            ));
        }
        let total = lambda[0] + lambda[1] + lambda[2];
        let norm = spreads.iter().map(|x| x * x).sum::<f64>();
        let g: [f64; 3] = std::array::from_fn(|i| spreads[i] * (total / norm / lambda[i]).sqrt());
        let gain = [g[0], g[1], g[2], g[2]];
        let matrix = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..4).map(|k| v[i][k] * gain[k] * v[j][k]).sum())
        });
        Self::new(matrix, mean)
    }

    /// The spreads a lattice of side lengths `shape` asks of its images: its three longest
    /// sides, longest first (a side of 1 for each missing axis of a lattice of fewer than
    /// three). The project's 7 x 12 x 4 lattice asks for `[12, 7, 4]`, as its box's edges
    /// (0.60, 0.35, 0.20 m) are.
    pub fn lattice_spreads(shape: &[usize]) -> [f64; 3] {
        let mut sides: Vec<f64> = shape.iter().map(|&x| x as f64).collect();
        sides.sort_by(|a, b| b.total_cmp(a));
        std::array::from_fn(|i| sides.get(i).copied().unwrap_or(1.0))
    }

    /// `T`, row-major.
    pub fn matrix(&self) -> &Mat4 {
        &self.matrix
    }
    /// `m`.
    pub fn mean(&self) -> &[f64; 4] {
        &self.mean
    }
    /// `T^-1`, row-major.
    pub fn inverse(&self) -> &Mat4 {
        &self.inverse
    }

    /// `u' = T (u - m)`: a retinal image as the learner sees it.
    #[inline]
    pub fn apply(&self, u: &[f64; 4]) -> [f64; 4] {
        let d = [
            u[0] - self.mean[0],
            u[1] - self.mean[1],
            u[2] - self.mean[2],
            u[3] - self.mean[3],
        ];
        self.matrix.map(|row| dot(&row, &d))
    }

    /// `u = T^-1 u' + m`: the retinal image of what the learner sees as `u'` (its `w`, say).
    pub fn to_retina(&self, u: &[f64; 4]) -> [f64; 4] {
        let mut x = self.inverse.map(|row| dot(&row, u));
        for (xk, m) in x.iter_mut().zip(&self.mean) {
            *xk += m;
        }
        x
    }
}

/// The identity, the transform of a learner without whitening.
pub(crate) const IDENTITY: Mat4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn dot(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// The eigen-decomposition `c = V diag(lambda) V^T` of a symmetric 4 x 4 matrix by cyclic Jacobi
/// rotations: eigenvalues in decreasing order, eigenvectors the columns of `V` (orthonormal).
pub(crate) fn symmetric_eigen(c: &Mat4) -> ([f64; 4], Mat4) {
    let mut a = *c;
    let mut v = [[0.0; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..64 {
        let off: f64 = (0..4)
            .flat_map(|p| (p + 1..4).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        let diag: f64 = (0..4).map(|p| a[p][p] * a[p][p]).sum();
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if a[p][q] == 0.0 {
                    continue;
                }
                // The rotation in the (p, q) plane that zeroes a[p][q] (the smaller angle).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let cs = 1.0 / (t * t + 1.0).sqrt();
                let sn = t * cs;
                for row in &mut a {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = cs * akp - sn * akq;
                    row[q] = sn * akp + cs * akq;
                }
                let (ap, aq) = (a[p], a[q]);
                a[p] = std::array::from_fn(|k| cs * ap[k] - sn * aq[k]);
                a[q] = std::array::from_fn(|k| sn * ap[k] + cs * aq[k]);
                for row in &mut v {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = cs * vp - sn * vq;
                    row[q] = sn * vp + cs * vq;
                }
            }
        }
    }
    let mut order = [0, 1, 2, 3];
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]).then(i.cmp(&j)));
    let lambda = order.map(|i| a[i][i]);
    let vectors = std::array::from_fn(|r| order.map(|i| v[r][i]));
    (lambda, vectors)
}

/// The inverse of a 4 x 4 matrix by Gauss-Jordan elimination with partial pivoting, or `None`
/// when it is singular (a pivot below `1e-300` or a non-finite result).
fn invert(m: &Mat4) -> Option<Mat4> {
    let mut a = *m;
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        // Written so that a NaN pivot is refused too.
        let regular = a[pivot][col].abs() > 1e-300;
        if !regular {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let p = a[col][col];
        for k in 0..4 {
            a[col][k] /= p;
            inv[col][k] /= p;
        }
        for r in 0..4 {
            if r != col {
                let f = a[r][col];
                for k in 0..4 {
                    a[r][k] -= f * a[col][k];
                    inv[r][k] -= f * inv[col][k];
                }
            }
        }
    }
    inv.as_flattened()
        .iter()
        .all(|x| x.is_finite())
        .then_some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[k][j]).sum()))
    }

    fn transpose(a: &Mat4) -> Mat4 {
        std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
    }

    /// A rotation of R^4 (a product of plane rotations): a known, non-trivial basis.
    fn rotation() -> Mat4 {
        let mut r = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        for (p, q, angle) in [(0, 1, 0.4), (1, 2, -0.9), (2, 3, 1.3), (0, 3, 0.2)] {
            let mut g = [[0.0; 4]; 4];
            for (i, row) in g.iter_mut().enumerate() {
                row[i] = 1.0;
            }
            let (c, s) = (f64::cos(angle), f64::sin(angle));
            g[p][p] = c;
            g[q][q] = c;
            g[p][q] = -s;
            g[q][p] = s;
            r = mul(&r, &g);
        }
        r
    }

    fn covariance(images: &[[f64; 4]]) -> Mat4 {
        let n = images.len() as f64;
        let mean: [f64; 4] = std::array::from_fn(|k| images.iter().map(|u| u[k]).sum::<f64>() / n);
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                images
                    .iter()
                    .map(|u| (u[i] - mean[i]) * (u[j] - mean[j]))
                    .sum::<f64>()
                    / n
            })
        })
    }

    #[test]
    fn eigen_decomposes_a_known_matrix() {
        let r = rotation();
        let lambda = [4.0, 1.0, 0.25, 1e-4];
        let diag: Mat4 =
            std::array::from_fn(|i| std::array::from_fn(|j| if i == j { lambda[i] } else { 0.0 }));
        let c = mul(&mul(&r, &diag), &transpose(&r));
        let (l, v) = symmetric_eigen(&c);
        for k in 0..4 {
            assert!((l[k] - lambda[k]).abs() < 1e-12, "{l:?}");
        }
        let vtv = mul(&transpose(&v), &v);
        let back = mul(
            &mul(
                &v,
                &std::array::from_fn(|i| std::array::from_fn(|j| if i == j { l[i] } else { 0.0 })),
            ),
            &transpose(&v),
        );
        for i in 0..4 {
            for j in 0..4 {
                assert!((vtv[i][j] - f64::from(u8::from(i == j))).abs() < 1e-12);
                assert!((back[i][j] - c[i][j]).abs() < 1e-12);
            }
        }
    }

    /// Images with a known covariance (three spreads along a rotated basis, 16 times thinner in
    /// the third, nearly none in the fourth): after whitening the three have the same variance,
    /// the mean of the three, the fourth the third's gain, and the mean is 0.
    #[test]
    fn whitens_a_known_covariance() {
        let r = rotation();
        let sd = [0.2, 0.1, 0.2 / 16.0, 1e-4];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let images: Vec<[f64; 4]> = (0..4000)
            .map(|_| {
                let z: [f64; 4] = std::array::from_fn(|k| sd[k] * (rng.random::<f64>() - 0.5));
                std::array::from_fn(|i| 0.3 + (0..4).map(|k| r[i][k] * z[k]).sum::<f64>())
            })
            .collect();
        let c = covariance(&images);
        let (lambda, _) = symmetric_eigen(&c);
        let w = Whitening::estimate(&images, [1.0; 3]).unwrap();
        let white: Vec<[f64; 4]> = images.iter().map(|u| w.apply(u)).collect();
        let cw = covariance(&white);
        let (lw, vw) = symmetric_eigen(&cw);
        let s2 = (lambda[0] + lambda[1] + lambda[2]) / 3.0;
        for k in 0..3 {
            assert!((lw[k] / s2 - 1.0).abs() < 1e-9, "{lw:?} vs {s2}");
        }
        // The fourth direction keeps its ratio to the third.
        assert!((lw[3] / s2 - lambda[3] / lambda[2]).abs() < 1e-9, "{lw:?}");
        // ... and it is the input's fourth direction (r's last column, up to sign).
        let along: f64 = (0..4).map(|i| vw[i][3] * r[i][3]).sum();
        assert!((along.abs() - 1.0).abs() < 1e-6, "{along}");
        let mean: [f64; 4] =
            std::array::from_fn(|k| white.iter().map(|u| u[k]).sum::<f64>() / 4000.0);
        assert!(mean.iter().all(|m| m.abs() < 1e-12), "{mean:?}");
        // T is symmetric, and to_retina undoes apply.
        for i in 0..4 {
            for j in 0..4 {
                assert!((w.matrix()[i][j] - w.matrix()[j][i]).abs() < 1e-12);
            }
        }
        for u in &images[..20] {
            let back = w.to_retina(&w.apply(u));
            assert!(
                (0..4).all(|k| (back[k] - u[k]).abs() < 1e-12),
                "{back:?} {u:?}"
            );
        }
    }

    /// Spreads in a lattice's proportions: the whitened variances are in the ratios of their
    /// squares, widest to widest, and add up to the images' (the three manifold directions').
    #[test]
    fn whitens_to_the_lattice_s_proportions() {
        let r = rotation();
        let sd = [0.2, 0.1, 0.2 / 16.0, 1e-4];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let images: Vec<[f64; 4]> = (0..2000)
            .map(|_| {
                let z: [f64; 4] = std::array::from_fn(|k| sd[k] * (rng.random::<f64>() - 0.5));
                std::array::from_fn(|i| (0..4).map(|k| r[i][k] * z[k]).sum::<f64>())
            })
            .collect();
        let spreads = Whitening::lattice_spreads(&[7, 12, 4]);
        assert_eq!(spreads, [12.0, 7.0, 4.0]);
        let w = Whitening::estimate(&images, spreads).unwrap();
        let (lambda, v) = symmetric_eigen(&covariance(&images));
        let white: Vec<[f64; 4]> = images.iter().map(|u| w.apply(u)).collect();
        let (lw, vw) = symmetric_eigen(&covariance(&white));
        let total = lambda[0] + lambda[1] + lambda[2];
        for k in 0..3 {
            let want = total * spreads[k] * spreads[k] / (144.0 + 49.0 + 16.0);
            assert!((lw[k] / want - 1.0).abs() < 1e-9, "{lw:?}");
            // Each principal direction keeps its place (up to sign).
            let along: f64 = (0..4).map(|i| vw[i][k] * v[i][k]).sum();
            assert!((along.abs() - 1.0).abs() < 1e-6, "{k}: {along}");
        }
        assert!((lw[3] / lw[2] - lambda[3] / lambda[2]).abs() < 1e-9);
    }

    #[test]
    fn lattice_spreads_are_the_longest_sides() {
        assert_eq!(Whitening::lattice_spreads(&[5, 5]), [5.0, 5.0, 1.0]);
        assert_eq!(Whitening::lattice_spreads(&[3, 4, 5, 6]), [6.0, 5.0, 4.0]);
        assert_eq!(Whitening::lattice_spreads(&[2, 2, 2]), [2.0, 2.0, 2.0]);
    }

    #[test]
    fn isotropic_images_are_left_alone() {
        // Equal spreads along the axes: T is the identity (up to rounding), only m is taken off.
        let images: Vec<[f64; 4]> = (0..16)
            .map(|i| {
                let b = |k: usize| if i >> k & 1 == 1 { 1.0 } else { -1.0 };
                [2.0 + b(0), b(1), b(2), b(3)]
            })
            .collect();
        let w = Whitening::estimate(&images, [1.0; 3]).unwrap();
        for i in 0..4 {
            for j in 0..4 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((w.matrix()[i][j] - want).abs() < 1e-12, "{:?}", w.matrix());
            }
        }
        assert_eq!(w.mean(), &[2.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn degenerate_images_are_refused_naming_the_field() {
        let line: Vec<[f64; 4]> = (0..10).map(|i| [f64::from(i), 0.0, 0.0, 0.0]).collect();
        let plane: Vec<[f64; 4]> = (0..10)
            .map(|i| [f64::from(i), f64::from(i * i % 7), 0.0, 0.0])
            .collect();
        for images in [&line[..], &plane[..], &line[..3]] {
            let e = Whitening::estimate(images, [1.0; 3])
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("whitening: expected"), "{e}");
        }
        for spreads in [[1.0, 0.0, 1.0], [1.0, f64::NAN, 1.0], [-1.0, 1.0, 1.0]] {
            let e = Whitening::estimate(&line, spreads).unwrap_err().to_string();
            assert!(e.contains("spreads"), "{e}");
        }
        let e = Whitening::new([[0.0; 4]; 4], [0.0; 4])
            .unwrap_err()
            .to_string();
        assert!(e.contains("whitening.matrix"), "{e}");
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        let e = Whitening::new(m, [f64::NAN, 0.0, 0.0, 0.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("whitening.mean"), "{e}");
    }

    #[test]
    fn round_trips_through_json_to_the_bit() {
        let images: Vec<[f64; 4]> = (0..50)
            .map(|i| {
                let x = f64::from(i);
                [
                    x.sin(),
                    (0.3 * x).cos(),
                    0.01 * (1.7 * x).sin(),
                    0.2 * x.cos() + 0.1 * x.sin(),
                ]
            })
            .collect();
        let w = Whitening::estimate(&images, [1.0; 3]).unwrap();
        let json = serde_json::to_string(&w).unwrap();
        assert!(
            json.starts_with(r#"{"matrix":[["#) && !json.contains("inverse"),
            "{json}"
        );
        let back: Whitening = serde_json::from_str(&json).unwrap();
        assert_eq!(back, w);
        assert!(
            serde_json::from_str::<Whitening>(
                r#"{"matrix":[[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,0]],"mean":[0,0,0,0]}"#
            )
            .is_err()
        );
    }
}
