//! A boundary-value problem whose solution is a given closed-form field.
use std::sync::Arc;

use super::ExactField;
use crate::geometry::{Body, Edge, ParticleSet};
use crate::weak_form::{ComponentBc, EdgeCondition, MlpgParams, ModelSpec};

/// A body, particles and a closed-form field, with the edges where u is prescribed.
pub struct ManufacturedCase {
    /// The body.
    pub body: Body,
    /// Particles.
    pub particles: ParticleSet,
    /// The exact solution.
    pub field: Arc<dyn ExactField>,
    /// Edges with essential conditions u = u_exact; the others carry t̄ = σ_exact n.
    pub essential: Vec<Edge>,
}

/// The [`ModelSpec`] of a manufactured case: body force from A.18, tractions and
/// displacements from the exact field.
pub fn manufactured_spec(case: &ManufacturedCase, params: MlpgParams) -> ModelSpec {
    let plane = params.plane;
    let boundary = Edge::ALL
        .iter()
        .map(|&edge| {
            let component = |i: usize| {
                let (f, body) = (case.field.clone(), case.body.clone());
                if case.essential.contains(&edge) {
                    ComponentBc::Displacement(Arc::new(move |x| f.displacement(x)[i]))
                } else {
                    let n = edge.normal();
                    ComponentBc::Traction(Arc::new(move |x| {
                        let s = f.stress(&body, plane, x);
                        let t = [n[0] * s[0] + n[1] * s[2], n[0] * s[2] + n[1] * s[1]];
                        t[i]
                    }))
                }
            };
            EdgeCondition::whole(&case.body, edge, [component(0), component(1)])
        })
        .collect();
    let (f, body) = (case.field.clone(), case.body.clone());
    ModelSpec {
        body: case.body.clone(),
        particles: case.particles.clone(),
        params,
        boundary,
        body_force: Some(Arc::new(move |x| f.body_force(&body, plane, x))),
    }
}
