//! SSPH basis functions (Eqs. A.1–A.8) in 2-D with complete quadratics.
//!
//! ```text
//! f(ξ) ≈ P(ξ, x) Q(x),   P = [1, d₁, d₂, d₁², d₂², d₁d₂],  d = (ξ − x) / s  (scaled, see below)
//! Q(x) = [f, s₁ f,₁, s₂ f,₂, ½ s₁² f,₁₁, ½ s₂² f,₂₂, s₁s₂ f,₁₂]
//! C(x) = Σ_J W_J(x) Pᵀ(x_J, x) P(x_J, x)          (= H W Hᵀ, A.6; 6×6, symmetric positive definite)
//! Q(x) = C⁻¹ Σ_J W_J P_J f_J = Σ_J K_J f_J       (A.7)
//! K1_J = φ_J (function), K2_J = φ,₁_J, K3_J = φ,₂_J (first derivatives, A.8), and the
//! second-derivative rows — K2 is NOT ∂K1/∂x₁: each row is its own approximation.
//! ```
//! The offsets are scaled by the largest support half-width in each direction (s₁, s₂), so
//! that C is O(1) on anisotropic grids (dx = 0.5, dy = 0.1 in the 21×11 MMS grid) and its
//! condition number measures geometry, not units. The reciprocal 1-norm condition number of
//! the scaled C is checked against [`Ssph::RCOND_LIMIT`]; C is inverted by Cholesky.
use nalgebra::{Matrix6, Vector6};

use super::Kernel;
use crate::error::BasisError;
use crate::geometry::{ParticleSet, SupportIndex};

/// Values of the SSPH shape functions at one point: for each particle `ids[k]`,
/// `values[k] = [φ, φ,₁, φ,₂, φ,₁₁, φ,₂₂, φ,₁₂]`.
#[derive(Clone, Debug, Default)]
pub struct SmoothShape {
    /// Particles with positive weight at the point, ascending.
    pub ids: Vec<usize>,
    /// Shape function rows per particle.
    pub values: Vec<[f64; 6]>,
    /// Reciprocal 1-norm condition number of the scaled moment matrix at the point
    /// (exact: ‖C‖₁‖C⁻¹‖₁ of the 6×6 matrix).
    pub rcond: f64,
    weights: Vec<f64>,
}

/// A particle cloud with its supports: evaluates SSPH shape functions anywhere.
#[derive(Clone, Debug)]
pub struct Ssph {
    particles: ParticleSet,
    index: SupportIndex,
    kernel: Kernel,
}

impl Ssph {
    /// Smallest reciprocal condition number (1-norm) accepted for the scaled moment matrix.
    pub const RCOND_LIMIT: f64 = 1e-12;
    /// Fewest particles with positive weight (the number of Taylor coefficients).
    pub const MIN_NEIGHBOURS: usize = 6;

    /// Indexes the supports (half-widths `support_factor` × spacing) of `particles`.
    pub fn new(particles: ParticleSet, support_factor: f64, kernel: Kernel) -> Self {
        let index = SupportIndex::new(&particles, support_factor);
        Self {
            particles,
            index,
            kernel,
        }
    }

    /// The particles.
    pub fn particles(&self) -> &ParticleSet {
        &self.particles
    }

    /// Overwrites `out` with the shape functions at `x`.
    /// Does not allocate once `out` has grown to the largest support seen.
    ///
    /// # Errors
    /// [`BasisError::TooFewNeighbours`] or [`BasisError::IllConditioned`], naming `x`.
    ///
    /// # References
    /// Tsai et al. (2014), Eqs. A.2–A.8.
    pub fn shape_into(&self, out: &mut SmoothShape, x: [f64; 2]) -> Result<(), BasisError> {
        self.index.query_into(x, &mut out.ids);
        out.weights.clear();
        let mut scale = [0.0f64; 2];
        let mut kept = 0;
        for k in 0..out.ids.len() {
            let j = out.ids[k];
            let p = self.particles.positions[j];
            let r = self.index.radius(j);
            let w = self.kernel.weight([p[0] - x[0], p[1] - x[1]], r);
            if w > 0.0 {
                out.ids[kept] = j;
                out.weights.push(w);
                scale = [scale[0].max(r[0]), scale[1].max(r[1])];
                kept += 1;
            }
        }
        out.ids.truncate(kept);
        if kept < Self::MIN_NEIGHBOURS {
            return Err(BasisError::TooFewNeighbours {
                x: x[0],
                y: x[1],
                found: kept,
                needed: Self::MIN_NEIGHBOURS,
            });
        }
        let taylor = |j: usize| {
            let p = self.particles.positions[j];
            let (d1, d2) = ((p[0] - x[0]) / scale[0], (p[1] - x[1]) / scale[1]);
            Vector6::new(1.0, d1, d2, d1 * d1, d2 * d2, d1 * d2)
        };
        let mut c = Matrix6::<f64>::zeros();
        for (&j, &w) in out.ids.iter().zip(&out.weights) {
            let p = taylor(j);
            c.syger(w, &p, &p, 1.0);
        }
        let ill = |rcond: f64| BasisError::IllConditioned {
            x: x[0],
            y: x[1],
            rcond,
            limit: Self::RCOND_LIMIT,
            found: kept,
        };
        // syger fills the lower triangle only: mirror it before Cholesky and the norm.
        c.fill_upper_triangle_with_lower_triangle();
        let g = c.cholesky().ok_or_else(|| ill(0.0))?.inverse();
        let rcond = 1.0 / (one_norm(&c) * one_norm(&g));
        if rcond.is_nan() || rcond < Self::RCOND_LIMIT {
            return Err(ill(rcond));
        }
        out.rcond = rcond;
        let (s1, s2) = (scale[0], scale[1]);
        out.values.clear();
        for (&j, &w) in out.ids.iter().zip(&out.weights) {
            let a = g * taylor(j) * w;
            out.values.push([
                a[0],
                a[1] / s1,
                a[2] / s2,
                2.0 * a[3] / (s1 * s1),
                2.0 * a[4] / (s2 * s2),
                a[5] / (s1 * s2),
            ]);
        }
        Ok(())
    }
}

fn one_norm(m: &Matrix6<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{uniform_coordinates, Body};
    use crate::material::Elastic;

    fn cloud(nx: usize, ny: usize, jitter: f64, factor: f64) -> Ssph {
        let body = Body::rectangle([0.0, 10.0], [0.0, 1.0], Elastic::new(1.0, 0.3).unwrap()).unwrap();
        let xs = uniform_coordinates(0.0, 10.0, nx).unwrap();
        let ys = uniform_coordinates(0.0, 1.0, ny).unwrap();
        let p = ParticleSet::tensor(&xs, &ys)
            .unwrap()
            .jittered(&body, jitter, 11)
            .unwrap();
        Ssph::new(p, factor, Kernel::new(0.5).unwrap())
    }

    #[test]
    fn too_small_support_is_an_error_naming_the_point() {
        let s = cloud(11, 5, 0.0, 0.9);
        let mut out = SmoothShape::default();
        let err = s.shape_into(&mut out, [5.0, 0.5]).unwrap_err();
        assert!(matches!(err, BasisError::TooFewNeighbours { .. }), "{err}");
        assert!(err.to_string().contains("5.000000"));
    }

    #[test]
    fn collinear_support_is_ill_conditioned() {
        // One row of particles: C is singular in the x₂ direction.
        let positions: Vec<[f64; 2]> = uniform_coordinates(0.0, 10.0, 21)
            .unwrap()
            .into_iter()
            .map(|x| [x, 0.0])
            .collect();
        let spacings = vec![[0.5, 0.5]; positions.len()];
        let s = Ssph::new(ParticleSet { positions, spacings }, 3.0, Kernel::new(0.5).unwrap());
        let mut out = SmoothShape::default();
        let err = s.shape_into(&mut out, [5.0, 0.0]).unwrap_err();
        assert!(
            matches!(
                err,
                BasisError::IllConditioned { .. } | BasisError::TooFewNeighbours { .. }
            ),
            "{err}"
        );
    }

    /// A quadratic with all six coefficients nonzero, and its derivatives.
    fn quadratic(x: [f64; 2]) -> [f64; 6] {
        let (a, b) = (x[0], x[1]);
        let f = 1.3 - 0.7 * a + 2.1 * b + 0.4 * a * a - 1.1 * b * b + 0.9 * a * b;
        [f, -0.7 + 0.8 * a + 0.9 * b, 2.1 - 2.2 * b + 0.9 * a, 0.8, -2.2, 0.9]
    }

    fn check_reproduction(s: &Ssph, seed: u64) {
        let mut rng = crate::geometry::SplitMix64(seed);
        let mut out = SmoothShape::default();
        for _ in 0..500 {
            let x = [10.0 * rng.uniform(), rng.uniform()];
            s.shape_into(&mut out, x).unwrap();
            let exact = quadratic(x);
            for row in 0..6 {
                let approx: f64 = out
                    .ids
                    .iter()
                    .zip(&out.values)
                    .map(|(&j, v)| v[row] * quadratic(s.particles.positions[j])[0])
                    .sum();
                let scale = exact.iter().map(|v| v.abs()).fold(0.0, f64::max);
                assert!(
                    (approx - exact[row]).abs() <= 1e-9 * scale,
                    "row {row} at {x:?}: {approx} vs {}",
                    exact[row]
                );
            }
        }
    }

    #[test]
    fn reproduces_quadratics_on_a_regular_anisotropic_grid() {
        // 21 × 11 over 10 × 1: dx = 0.5, dy = 0.1 (a circular support of 4 dy would fail).
        check_reproduction(&cloud(21, 11, 0.0, 2.5), 1);
    }

    #[test]
    fn reproduces_quadratics_on_a_jittered_cloud() {
        check_reproduction(&cloud(21, 11, 0.3, 2.5), 2);
        check_reproduction(&cloud(41, 9, 0.3, 3.5), 3);
    }

    #[test]
    fn partition_of_unity_and_zero_gradient_sum() {
        let s = cloud(11, 9, 0.3, 2.0);
        let mut out = SmoothShape::default();
        for x in [[0.0, 0.0], [10.0, 1.0], [3.3, 0.41], [7.9, 0.999]] {
            s.shape_into(&mut out, x).unwrap();
            let sum: [f64; 3] = (0..3)
                .map(|r| out.values.iter().map(|v| v[r]).sum())
                .collect::<Vec<_>>()
                .try_into()
                .unwrap();
            assert!(
                (sum[0] - 1.0).abs() < 1e-12 && sum[1].abs() < 1e-10 && sum[2].abs() < 1e-10,
                "{sum:?}"
            );
        }
    }
}
