//! Canonical small models reused by doctests, tests and benchmarks.
use std::sync::Arc;

use crate::error::BulkError;
use crate::geometry::{uniform_coordinates, Body, Edge, Layer, ParticleSet};
use crate::material::{Elastic, Plane};
use crate::par::Par;
use crate::specimen::{manufactured_spec, BimaterialField, ManufacturedCase, MmsBeamField, QuadraticField};
use crate::weak_form::{ElasticModel, MlpgParams};

/// The beam of §4.1: L = 10, H = 1 [mm], E = 1 MPa, ν = 0.3.
pub fn mms_beam_body() -> Body {
    Body::rectangle([0.0, 10.0], [0.0, 1.0], Elastic { e: 1.0, nu: 0.3 }).expect("constant, valid beam")
}

/// nx × ny uniform particles on `body`, each interior one jittered by up to `jitter` × spacing.
pub fn grid(body: &Body, nx: usize, ny: usize, jitter: f64) -> Result<ParticleSet, BulkError> {
    let ([x0, x1], [y0, y1]) = (body.x_range(), body.y_range());
    let p = ParticleSet::tensor(&uniform_coordinates(x0, x1, nx)?, &uniform_coordinates(y0, y1, ny)?)?;
    Ok(p.jittered(body, jitter, 2014)?)
}

/// The manufactured solution of §4.1 (Eq. 4.1) on an nx × ny grid: u prescribed on x₁ = 0,
/// tractions on the other edges, body force from A.18.
pub fn mms_case(nx: usize, ny: usize, jitter: f64) -> Result<ManufacturedCase, BulkError> {
    let body = mms_beam_body();
    Ok(ManufacturedCase {
        particles: grid(&body, nx, ny, jitter)?,
        body,
        field: Arc::new(MmsBeamField { l: 10.0, h: 1.0 }),
        essential: vec![Edge::Left],
    })
}

/// The quadratic patch test on the §4.1 beam: returns the assembled model and the field.
pub fn quadratic_patch(nx: usize, ny: usize, jitter: f64) -> Result<(ElasticModel, QuadraticField), BulkError> {
    let body = mms_beam_body();
    let field = QuadraticField::default();
    let case = ManufacturedCase {
        particles: grid(&body, nx, ny, jitter)?,
        body,
        field: Arc::new(field),
        essential: vec![Edge::Left],
    };
    Ok((
        ElasticModel::build(manufactured_spec(&case, MlpgParams::default()), Par::default())?,
        field,
    ))
}

/// Aluminium (E 70 GPa, ν 0.33) on epoxy (E 3 GPa, ν 0.3), each layer `thickness` mm, over
/// a length of 10 mm, the interface at x₂ = 0 and particles on it.
pub fn bimaterial_case(
    nx: usize,
    ny_per_layer: usize,
    thickness: f64,
    s22: f64,
    s12: f64,
) -> Result<ManufacturedCase, BulkError> {
    let layers = vec![
        Layer {
            y_bottom: -thickness,
            y_top: 0.0,
            material: Elastic { e: 3000.0, nu: 0.3 },
        },
        Layer {
            y_bottom: 0.0,
            y_top: thickness,
            material: Elastic { e: 70_000.0, nu: 0.33 },
        },
    ];
    let body = Body::layered([0.0, 10.0], layers)?;
    let lower = uniform_coordinates(-thickness, 0.0, ny_per_layer)?;
    let upper = uniform_coordinates(0.0, thickness, ny_per_layer)?;
    let ys: Vec<f64> = lower.iter().chain(upper.iter().skip(1)).copied().collect();
    let particles = ParticleSet::tensor(&uniform_coordinates(0.0, 10.0, nx)?, &ys)?;
    let field = BimaterialField::new(body.clone(), Plane::Strain, 0.0, s22, s12);
    Ok(ManufacturedCase {
        body,
        particles,
        field: Arc::new(field),
        essential: vec![Edge::Bottom],
    })
}
