//! Canonical small models reused by doctests, tests and benchmarks.
use std::sync::Arc;

use crate::error::BulkError;
use crate::geometry::{uniform_coordinates, Body, Edge, Layer, ParticleSet};
use crate::material::{Elastic, Material, Orthotropic, Plane};
use crate::par::Par;
use crate::specimen::{manufactured_spec, BimaterialField, ManufacturedCase, MmsBeamField, QuadraticField};
use crate::weak_form::{ElasticModel, MlpgParams};

/// The beam of §4.1: L = 10, H = 1 \[mm\], E = 1 MPa, ν = 0.3.
pub fn mms_beam_body() -> Body {
    mms_beam_body_of(Elastic { e: 1.0, nu: 0.3 }.into())
}

/// The beam of §4.1 made of `material`.
pub fn mms_beam_body_of(material: Material) -> Body {
    Body::rectangle([0.0, 10.0], [0.0, 1.0], material).expect("constant, valid beam")
}

/// An orthotropic laminate scaled to E₁ = 1 MPa with the ratios of the `hartlen_dcb`
/// laminate (E₁/E₂ = 19.3/6.11, E₁/G₁₂ = 19.3/2.288 = 8.4), ν₁₂ = 0.3, ν₂₃ = 0.45 (for plane
/// strain): the orthotropic patch and manufactured-solution tests.
pub const LAMINATE: Orthotropic = Orthotropic {
    e1: 1.0,
    e2: 6.11 / 19.3,
    g12: 2.288 / 19.3,
    nu12: 0.3,
    nu23: Some(0.45),
};

/// nx × ny uniform particles on `body`, each interior one jittered by up to `jitter` × spacing.
pub fn grid(body: &Body, nx: usize, ny: usize, jitter: f64) -> Result<ParticleSet, BulkError> {
    let ([x0, x1], [y0, y1]) = (body.x_range(), body.y_range());
    let p = ParticleSet::tensor(&uniform_coordinates(x0, x1, nx)?, &uniform_coordinates(y0, y1, ny)?)?;
    Ok(p.jittered(body, jitter, 2014)?)
}

/// The manufactured solution of §4.1 (Eq. 4.1) on an nx × ny grid: u prescribed on x₁ = 0,
/// tractions on the other edges, body force from A.18.
pub fn mms_case(nx: usize, ny: usize, jitter: f64) -> Result<ManufacturedCase, BulkError> {
    mms_case_of(Elastic { e: 1.0, nu: 0.3 }.into(), nx, ny, jitter)
}

/// The manufactured solution of §4.1 on the beam made of `material`.
pub fn mms_case_of(material: Material, nx: usize, ny: usize, jitter: f64) -> Result<ManufacturedCase, BulkError> {
    let body = mms_beam_body_of(material);
    Ok(ManufacturedCase {
        particles: grid(&body, nx, ny, jitter)?,
        body,
        field: Arc::new(MmsBeamField { l: 10.0, h: 1.0 }),
        essential: vec![Edge::Left],
    })
}

/// The quadratic patch test on the §4.1 beam: returns the assembled model and the field.
pub fn quadratic_patch(nx: usize, ny: usize, jitter: f64) -> Result<(ElasticModel, QuadraticField), BulkError> {
    quadratic_patch_of(
        Elastic { e: 1.0, nu: 0.3 }.into(),
        MlpgParams::default(),
        nx,
        ny,
        jitter,
    )
}

/// The quadratic patch test on the §4.1 beam made of `material`, with `params`.
pub fn quadratic_patch_of(
    material: Material,
    params: MlpgParams,
    nx: usize,
    ny: usize,
    jitter: f64,
) -> Result<(ElasticModel, QuadraticField), BulkError> {
    let body = mms_beam_body_of(material);
    let field = QuadraticField::default();
    let case = ManufacturedCase {
        particles: grid(&body, nx, ny, jitter)?,
        body,
        field: Arc::new(field),
        essential: vec![Edge::Left],
    };
    Ok((
        ElasticModel::build(manufactured_spec(&case, params), Par::default())?,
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
    let materials = [
        Elastic { e: 3000.0, nu: 0.3 }.into(),
        Elastic { e: 70_000.0, nu: 0.33 }.into(),
    ];
    bimaterial_case_of(materials, Plane::Strain, nx, ny_per_layer, thickness, s22, s12)
}

/// The bimaterial patch of [`bimaterial_case`] with `materials` (lower, upper) in `plane`.
pub fn bimaterial_case_of(
    materials: [Material; 2],
    plane: Plane,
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
            material: materials[0],
        },
        Layer {
            y_bottom: 0.0,
            y_top: thickness,
            material: materials[1],
        },
    ];
    let body = Body::layered([0.0, 10.0], layers)?;
    let lower = uniform_coordinates(-thickness, 0.0, ny_per_layer)?;
    let upper = uniform_coordinates(0.0, thickness, ny_per_layer)?;
    let ys: Vec<f64> = lower.iter().chain(upper.iter().skip(1)).copied().collect();
    let particles = ParticleSet::tensor(&uniform_coordinates(0.0, 10.0, nx)?, &ys)?;
    let field = BimaterialField::new(body.clone(), plane, 0.0, s22, s12);
    Ok(ManufacturedCase {
        body,
        particles,
        field: Arc::new(field),
        essential: vec![Edge::Bottom],
    })
}
