//! Post-processing: displacement, strain and stress anywhere, reactions on Γ_u.
use super::local::traction_rows;
use super::{ElasticModel, SolveTimings};
use crate::basis::PointShape;
use crate::error::{BasisError, InputError, SolveError};
use crate::geometry::Edge;
use crate::material::stress;

/// Displacement [mm], strain (ε₁₁, ε₂₂, γ₁₂) and stress (σ₁₁, σ₂₂, σ₁₂) [MPa] at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointFields {
    /// u = Σ N_J û_J.
    pub displacement: [f64; 2],
    /// ε = Σ B_J û_J (SSPH derivative rows, not derivatives of K1).
    pub strain: [f64; 3],
    /// σ = D ε with the material of the layer at the point.
    pub stress: [f64; 3],
}

/// The solved fictitious nodal values û of an [`ElasticModel`].
pub struct ElasticSolution<'m> {
    model: &'m ElasticModel,
    u_hat: Vec<f64>,
    /// Timings of the LU solve.
    pub timings: SolveTimings,
}

impl<'m> ElasticSolution<'m> {
    pub(crate) fn new(model: &'m ElasticModel, u_hat: Vec<f64>, timings: SolveTimings) -> Self {
        Self { model, u_hat, timings }
    }

    /// Fictitious nodal values û (2 per particle, component fastest).
    pub fn nodal_values(&self) -> &[f64] {
        &self.u_hat
    }

    /// The model this solves.
    pub fn model(&self) -> &ElasticModel {
        self.model
    }

    /// Fields at `x` using the caller's workspace (does not allocate once it has grown).
    pub fn fields_with(&self, ws: &mut PointShape, x: [f64; 2]) -> Result<PointFields, BasisError> {
        let body = &self.model.spec.body;
        if !body.contains(x) {
            return Err(BasisError::OutsideBody { x: x[0], y: x[1] });
        }
        self.model.approx.shape_into(ws, x)?;
        let mut u = [0.0; 2];
        let mut eps = [0.0; 3];
        for k in 0..ws.ids.len() {
            let j = ws.ids[k];
            let uh = [self.u_hat[2 * j], self.u_hat[2 * j + 1]];
            for r in 0..2 {
                u[r] += ws.n[k][r][0] * uh[0] + ws.n[k][r][1] * uh[1];
            }
            for r in 0..3 {
                eps[r] += ws.b[k][r][0] * uh[0] + ws.b[k][r][1] * uh[1];
            }
        }
        let d = body.layers()[body.layer_at(x[1])]
            .material
            .d_matrix(self.model.spec.params.plane);
        Ok(PointFields {
            displacement: u,
            strain: eps,
            stress: stress(&d, eps),
        })
    }

    /// Fields at `x`.
    pub fn fields(&self, x: [f64; 2]) -> Result<PointFields, BasisError> {
        self.fields_with(&mut PointShape::default(), x)
    }

    /// Displacement at `x` [mm].
    pub fn displacement(&self, x: [f64; 2]) -> Result<[f64; 2], BasisError> {
        Ok(self.fields(x)?.displacement)
    }

    /// Resultant force per unit width [N/mm] of the tractions t = σ n on the part
    /// `range` of `edge` (the reaction where displacements are prescribed), by Gauss
    /// quadrature on pieces of at most one particle spacing, split at interfaces.
    pub fn reaction(&self, edge: Edge, range: [f64; 2]) -> Result<[f64; 2], SolveError> {
        let spec = &self.model.spec;
        let (line, [a, b]) = spec.body.edge_line(edge);
        InputError::require(
            range[0] < range[1] && range[0] >= a && range[1] <= b,
            "reaction range",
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
        let mut force = [0.0; 2];
        for w in breaks.windows(2) {
            let pieces = ((w[1] - w[0]) / h_min).ceil().max(1.0) as usize;
            for k in 0..pieces {
                let (s0, s1) = (
                    w[0] + (w[1] - w[0]) * k as f64 / pieces as f64,
                    w[0] + (w[1] - w[0]) * (k + 1) as f64 / pieces as f64,
                );
                for (s, wq) in self.model.rule.on_interval(s0, s1) {
                    let x = if edge.is_horizontal() { [s, line] } else { [line, s] };
                    let f = self.fields_with(&mut ws, x).map_err(SolveError::Post)?;
                    let sig = f.stress;
                    let t = traction_rows(n, &[[sig[0], 0.0], [sig[1], 0.0], [sig[2], 0.0]]);
                    force[0] += wq * t[0][0];
                    force[1] += wq * t[1][0];
                }
            }
        }
        Ok(force)
    }
}
