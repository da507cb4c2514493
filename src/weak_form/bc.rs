//! Boundary conditions on the edges of a rectangular body (Eqs. A.19–A.20).
use std::sync::Arc;

use crate::error::InputError;
use crate::geometry::{Body, Edge};

/// A scalar function of position, e.g. a prescribed displacement component \[mm\] or
/// traction component \[MPa\].
pub type ScalarField = Arc<dyn Fn([f64; 2]) -> f64 + Send + Sync>;
/// A vector function of position, e.g. a body force \[N/mm³\].
pub type VectorField = Arc<dyn Fn([f64; 2]) -> [f64; 2] + Send + Sync>;

/// What is prescribed for one displacement component on a boundary segment.
#[derive(Clone)]
pub enum ComponentBc {
    /// Traction component t̄_i \[MPa\] (natural condition, A.20).
    Traction(ScalarField),
    /// Displacement component ū_i \[mm\] (essential condition by penalty, A.19).
    Displacement(ScalarField),
}

impl ComponentBc {
    /// A constant traction component.
    pub fn traction(value: f64) -> Self {
        ComponentBc::Traction(Arc::new(move |_| value))
    }

    /// A constant displacement component.
    pub fn displacement(value: f64) -> Self {
        ComponentBc::Displacement(Arc::new(move |_| value))
    }
}

/// Conditions on the part `range` (coordinate along the edge: x₁ for bottom/top, x₂ for
/// left/right) of one edge. Parts of the boundary without a condition are traction-free.
#[derive(Clone)]
pub struct EdgeCondition {
    /// The edge.
    pub edge: Edge,
    /// Range along the edge \[mm\].
    pub range: [f64; 2],
    /// Component 1 and component 2.
    pub components: [ComponentBc; 2],
}

impl EdgeCondition {
    /// The same condition on a whole edge of `body`.
    pub fn whole(body: &Body, edge: Edge, components: [ComponentBc; 2]) -> Self {
        Self {
            edge,
            range: body.edge_line(edge).1,
            components,
        }
    }

    /// Checks that `conditions` lie on the edges of `body` and do not overlap.
    pub fn validate_all(conditions: &[EdgeCondition], body: &Body) -> Result<(), InputError> {
        for (k, c) in conditions.iter().enumerate() {
            let (_, [a, b]) = body.edge_line(c.edge);
            let tol = 1e-9 * (b - a);
            InputError::require(
                c.range[0] < c.range[1] && c.range[0] >= a - tol && c.range[1] <= b + tol,
                "boundary condition range",
                "a non-empty range within its edge",
                format!("condition {k} on {:?}: {:?}", c.edge, c.range),
            )?;
            for (m, d) in conditions.iter().enumerate().skip(k + 1) {
                let overlap = c.edge == d.edge && c.range[0] < d.range[1] - tol && d.range[0] < c.range[1] - tol;
                InputError::require(
                    !overlap,
                    "boundary condition range",
                    "no two conditions overlap",
                    format!("conditions {k} and {m}"),
                )?;
            }
        }
        Ok(())
    }
}
