//! Linear functionals of the nodal values: edge traction resultants (reactions, loads).
use std::collections::BTreeMap;

use super::local::traction_rows;
use super::ElasticModel;
use crate::basis::PointShape;
use crate::error::{BulkError, InputError};
use crate::geometry::Edge;
use crate::material::stress;

impl ElasticModel {
    /// Coefficients c such that the resultant ∫ t dΓ \[N/mm\] of the tractions t = σ n over the
    /// part `range` of `edge` equals Σ_dof c\[dof\] û\[dof\] (first entry for t₁, second for
    /// t₂). Gauss quadrature on pieces of at most one particle spacing, split at interfaces.
    pub fn edge_traction_functional(&self, edge: Edge, range: [f64; 2]) -> Result<Vec<(usize, [f64; 2])>, BulkError> {
        let spec = &self.spec;
        let (line, [a, b]) = spec.body.edge_line(edge);
        let tol = 1e-9 * (b - a);
        InputError::require(
            range[0] < range[1] && range[0] >= a - tol && range[1] <= b + tol,
            "traction range",
            "a range within the edge",
            format!("{range:?}"),
        )?;
        let h_min = spec
            .particles
            .spacings
            .iter()
            .map(|h| if edge.is_horizontal() { h[0] } else { h[1] })
            .fold(f64::INFINITY, f64::min);
        let mut breaks: Vec<f64> = vec![range[0], range[1]];
        if !edge.is_horizontal() {
            breaks.extend(spec.body.interfaces().filter(|&y| y > range[0] && y < range[1]));
        }
        breaks.sort_by(f64::total_cmp);
        let n = edge.normal();
        let mut ws = PointShape::default();
        let mut coef: BTreeMap<usize, [f64; 2]> = BTreeMap::new();
        for w in breaks.windows(2) {
            let pieces = ((w[1] - w[0]) / h_min).ceil().max(1.0) as usize;
            let d = spec.body.layers()[spec.body.layer_at(0.5 * (w[0] + w[1]))]
                .material
                .d_matrix(spec.params.plane);
            for k in 0..pieces {
                let s0 = w[0] + (w[1] - w[0]) * k as f64 / pieces as f64;
                let s1 = w[0] + (w[1] - w[0]) * (k + 1) as f64 / pieces as f64;
                for (s, wq) in self.rule.on_interval(s0, s1) {
                    let x = if edge.is_horizontal() { [s, line] } else { [line, s] };
                    let layer_d = if edge.is_horizontal() {
                        spec.body.layers()[spec.body.layer_at(x[1])]
                            .material
                            .d_matrix(spec.params.plane)
                    } else {
                        d
                    };
                    self.approx.shape_into(&mut ws, x).map_err(BulkError::Post)?;
                    for (k, &j) in ws.ids.iter().enumerate() {
                        let b = ws.b[k];
                        for col in 0..2 {
                            let eps = [b[0][col], b[1][col], b[2][col]];
                            let sig = stress(&layer_d, eps);
                            let t = traction_rows(n, &[[sig[0], 0.0], [sig[1], 0.0], [sig[2], 0.0]]);
                            let entry = coef.entry(2 * j + col).or_insert([0.0; 2]);
                            entry[0] += wq * t[0][0];
                            entry[1] += wq * t[1][0];
                        }
                    }
                }
            }
        }
        Ok(coef.into_iter().collect())
    }
}
