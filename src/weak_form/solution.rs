//! Post-processing: displacement, strain and stress anywhere, reactions on Γ_u.
use super::{ElasticModel, SolveTimings};
use crate::basis::PointShape;
use crate::error::{BasisError, BulkError};
use crate::geometry::Edge;
use crate::material::stress;

/// Displacement \[mm\], strain (ε₁₁, ε₂₂, γ₁₂) and stress (σ₁₁, σ₂₂, σ₁₂) \[MPa\] at a point.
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

    /// Displacement at `x` \[mm\].
    pub fn displacement(&self, x: [f64; 2]) -> Result<[f64; 2], BasisError> {
        Ok(self.fields(x)?.displacement)
    }

    /// Resultant force per unit width \[N/mm\] of the tractions t = σ n on the part `range`
    /// of `edge` (the reaction where displacements are prescribed); see
    /// [`ElasticModel::edge_traction_functional`].
    pub fn reaction(&self, edge: Edge, range: [f64; 2]) -> Result<[f64; 2], BulkError> {
        let functional = self.model.edge_traction_functional(edge, range)?;
        let mut force = [0.0; 2];
        for (dof, c) in functional {
            force[0] += c[0] * self.u_hat[dof];
            force[1] += c[1] * self.u_hat[dof];
        }
        Ok(force)
    }
}
