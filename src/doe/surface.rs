//! The quadratic response surface of Eq. 5.1, its least-squares fit and canonical analysis.
//!
//! ```text
//! Y(x) = β₀ + bᵀx + xᵀB x,   b = (β₁, β₂),  B = [[β₁₁, β₁₂/2], [β₁₂/2, β₂₂]]
//! stationary point x_s = −½ B⁻¹ b;  canonical form: eigenvalues of B (both > 0: minimum,
//! both < 0: maximum, mixed signs: saddle)
//! ```
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::error::InputError;

/// Nature of the stationary point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StationaryKind {
    /// Both eigenvalues of B positive.
    Minimum,
    /// Both negative.
    Maximum,
    /// Mixed signs.
    Saddle,
    /// An eigenvalue vanishes (a ridge): no isolated stationary point.
    Ridge,
}

/// A fitted quadratic in coded variables.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuadraticSurface {
    /// β₀, β₁, β₂, β₁₁, β₂₂, β₁₂.
    pub beta: [f64; 6],
    /// Coefficient of determination.
    pub r2: f64,
    /// Adjusted R² (n − 6 degrees of freedom).
    pub adj_r2: f64,
    /// Residual Y − Ŷ per design point.
    pub residuals: Vec<f64>,
}

fn terms(x: [f64; 2]) -> [f64; 6] {
    [1.0, x[0], x[1], x[0] * x[0], x[1] * x[1], x[0] * x[1]]
}

impl QuadraticSurface {
    /// Least-squares fit to `y` at coded points `x`. Requirement: ≥ 6 points not on a conic.
    pub fn fit(x: &[[f64; 2]], y: &[f64]) -> Result<Self, InputError> {
        InputError::require(
            x.len() == y.len() && x.len() >= 6,
            "design points",
            "at least 6 points with values",
            x.len(),
        )?;
        InputError::require(
            y.iter().all(|v| v.is_finite()),
            "objective values",
            "finite",
            "NaN or infinite",
        )?;
        let a = DMatrix::from_fn(x.len(), 6, |i, j| terms(x[i])[j]);
        let b = DVector::from_column_slice(y);
        let svd = a.clone().svd(true, true);
        let smin = svd.singular_values.min();
        InputError::require(
            smin > 1e-10 * svd.singular_values.max(),
            "design points",
            "a design that determines all six β",
            smin,
        )?;
        let sol = svd.solve(&b, 1e-14).map_err(|e| InputError::Requirement {
            field: "response surface",
            requirement: "a least-squares solution",
            value: e.to_string(),
        })?;
        let beta = [sol[0], sol[1], sol[2], sol[3], sol[4], sol[5]];
        let fitted = &a * &sol;
        let residuals: Vec<f64> = (0..y.len()).map(|i| y[i] - fitted[i]).collect();
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
        let ss_res: f64 = residuals.iter().map(|r| r * r).sum();
        let r2 = if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 };
        let dof = y.len() as f64 - 6.0;
        let adj_r2 = if dof > 0.0 {
            1.0 - (1.0 - r2) * (y.len() as f64 - 1.0) / dof
        } else {
            f64::NAN
        };
        Ok(Self {
            beta,
            r2,
            adj_r2,
            residuals,
        })
    }

    /// Ŷ(x).
    pub fn value(&self, x: [f64; 2]) -> f64 {
        terms(x).iter().zip(&self.beta).map(|(t, b)| t * b).sum()
    }

    /// ∇Ŷ(x).
    pub fn gradient(&self, x: [f64; 2]) -> [f64; 2] {
        let b = self.beta;
        [
            b[1] + 2.0 * b[3] * x[0] + b[5] * x[1],
            b[2] + 2.0 * b[4] * x[1] + b[5] * x[0],
        ]
    }

    /// Eigenvalues of B, ascending.
    pub fn eigenvalues(&self) -> [f64; 2] {
        let (a, d, c) = (self.beta[3], self.beta[4], 0.5 * self.beta[5]);
        let (m, r) = (0.5 * (a + d), (0.25 * (a - d) * (a - d) + c * c).sqrt());
        [m - r, m + r]
    }

    /// The stationary point (coded) and its nature.
    pub fn stationary(&self) -> ([f64; 2], StationaryKind) {
        let [l1, l2] = self.eigenvalues();
        let scale = l1.abs().max(l2.abs()).max(f64::MIN_POSITIVE);
        if l1.abs() < 1e-9 * scale {
            return ([f64::NAN; 2], StationaryKind::Ridge);
        }
        let (a, d, c) = (self.beta[3], self.beta[4], 0.5 * self.beta[5]);
        let det = a * d - c * c;
        let (b1, b2) = (self.beta[1], self.beta[2]);
        // x_s = −½ B⁻¹ b
        let xs = [-0.5 * (d * b1 - c * b2) / det, -0.5 * (-c * b1 + a * b2) / det];
        let kind = if l1 > 0.0 {
            StationaryKind::Minimum
        } else if l2 < 0.0 {
            StationaryKind::Maximum
        } else {
            StationaryKind::Saddle
        };
        (xs, kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::doe::{ccd_points, CcdKind};

    #[test]
    fn too_few_points_are_refused() {
        assert!(QuadraticSurface::fit(&[[0.0, 0.0]; 5], &[1.0; 5]).is_err());
        // 9 points all on the x₁ axis cannot determine the x₂ terms
        let pts: Vec<[f64; 2]> = (0..9).map(|i| [i as f64, 0.0]).collect();
        assert!(QuadraticSurface::fit(&pts, &[1.0; 9]).is_err());
    }

    #[test]
    fn recovers_an_exact_quadratic_and_its_minimum() {
        let beta = [0.3, -0.2, 0.15, 0.5, 0.8, 0.1];
        let pts = ccd_points(CcdKind::Rotatable, 3);
        let y: Vec<f64> = pts
            .iter()
            .map(|&p| terms(p).iter().zip(&beta).map(|(t, b)| t * b).sum())
            .collect();
        let s = QuadraticSurface::fit(&pts, &y).unwrap();
        for k in 0..6 {
            assert!((s.beta[k] - beta[k]).abs() < 1e-12, "β{k}");
        }
        assert!((s.r2 - 1.0).abs() < 1e-12);
        let (xs, kind) = s.stationary();
        assert_eq!(kind, StationaryKind::Minimum);
        let g = s.gradient(xs);
        assert!(g[0].abs() < 1e-12 && g[1].abs() < 1e-12);
        // gradient against central differences
        let (h, x) = (1e-6, [0.3, -0.4]);
        let fd = [
            (s.value([x[0] + h, x[1]]) - s.value([x[0] - h, x[1]])) / (2.0 * h),
            (s.value([x[0], x[1] + h]) - s.value([x[0], x[1] - h])) / (2.0 * h),
        ];
        let g = s.gradient(x);
        assert!((g[0] - fd[0]).abs() < 1e-8 && (g[1] - fd[1]).abs() < 1e-8);
    }

    #[test]
    fn classifies_saddles_and_maxima() {
        let pts = ccd_points(CcdKind::FaceCentred, 2);
        for (beta, want) in [
            ([0.0, 0.1, 0.0, 1.0, -1.0, 0.0], StationaryKind::Saddle),
            ([0.0, 0.0, 0.2, -1.0, -2.0, 0.5], StationaryKind::Maximum),
        ] {
            let y: Vec<f64> = pts
                .iter()
                .map(|&p| terms(p).iter().zip(&beta).map(|(t, b)| t * b).sum())
                .collect();
            assert_eq!(QuadraticSurface::fit(&pts, &y).unwrap().stationary().1, want);
        }
    }
}
