//! Relative L2 errors of a computed field against an exact one.
//!
//! ```text
//! e_u = ‖u_h − u‖ / ‖u‖,   ‖u‖² = Σ_p (u₁² + u₂²)
//! e_σ = ‖σ_h − σ‖ / ‖σ‖,   ‖σ‖² = Σ_p (σ₁₁² + σ₂₂² + 2σ₁₂²);   each component alone too
//! ```
//! sums over the midpoints of an m₁ × m₂ grid of cells over the body (equal weights: the
//! midpoint rule of the domain integral).
use serde::Serialize;

use crate::basis::PointShape;
use crate::error::BulkError;
use crate::par::{map_indexed_with, Par};
use crate::specimen::ExactField;
use crate::weak_form::ElasticSolution;

/// Relative L2 errors over the body.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FieldErrors {
    /// Displacement (vector norm).
    pub err_u_l2: f64,
    /// Stress (tensor norm).
    pub err_sigma_l2: f64,
    /// σ₁₁ alone.
    pub err_s11_l2: f64,
    /// σ₂₂ alone.
    pub err_s22_l2: f64,
    /// σ₁₂ alone.
    pub err_s12_l2: f64,
}

/// Errors of `solution` against `exact` sampled at the midpoints of `cells` = (m₁, m₂).
pub fn relative_l2_errors(
    solution: &ElasticSolution<'_>,
    exact: &dyn ExactField,
    cells: [usize; 2],
    par: Par,
) -> Result<FieldErrors, BulkError> {
    let spec = solution.model().spec();
    let (body, plane) = (&spec.body, spec.params.plane);
    let ([x0, x1], [y0, y1]) = (body.x_range(), body.y_range());
    // Per point: [Δu², u², Δσ₁₁², σ₁₁², Δσ₂₂², σ₂₂², Δσ₁₂², σ₁₂²]
    let sums = map_indexed_with(cells[0] * cells[1], par, PointShape::default, |ws, k| {
        let (i, j) = (k / cells[1], k % cells[1]);
        let x = [
            x0 + (x1 - x0) * (i as f64 + 0.5) / cells[0] as f64,
            y0 + (y1 - y0) * (j as f64 + 0.5) / cells[1] as f64,
        ];
        let f = solution.fields_with(ws, x)?;
        let (u, s) = (exact.displacement(x), exact.stress(body, plane, x));
        let du = (f.displacement[0] - u[0]).powi(2) + (f.displacement[1] - u[1]).powi(2);
        let mut out = [du, u[0] * u[0] + u[1] * u[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for c in 0..3 {
            out[2 + 2 * c] = (f.stress[c] - s[c]).powi(2);
            out[3 + 2 * c] = s[c] * s[c];
        }
        Ok::<_, crate::error::BasisError>(out)
    });
    let mut total = [0.0; 8];
    for s in sums {
        let s = s.map_err(BulkError::Post)?;
        for (t, v) in total.iter_mut().zip(s) {
            *t += v;
        }
    }
    let rel = |e: f64, n: f64| if n > 0.0 { (e / n).sqrt() } else { e.sqrt() };
    Ok(FieldErrors {
        err_u_l2: rel(total[0], total[1]),
        err_sigma_l2: rel(
            total[2] + total[4] + 2.0 * total[6],
            total[3] + total[5] + 2.0 * total[7],
        ),
        err_s11_l2: rel(total[2], total[3]),
        err_s22_l2: rel(total[4], total[5]),
        err_s12_l2: rel(total[6], total[7]),
    })
}
