//! Cohesive patch test (§4.2, Figs. 4–5): two stiff blocks bonded by the cohesive law, the
//! lower one clamped at its base, the upper one displaced normally (mode I) or tangentially
//! (mode II) on its top face. The reaction per unit area must follow the law at the
//! separation the solver finds, through the whole softening branch.
//!
//! ```text
//!        u = (0, λ) or (λ, 0) on top
//!   ┌──────────────────────┐
//!   │ upper block E = 1e6  │ H
//!   ╞══════ cohesive ══════╡ x₂ = 0   K0 = 1000 N/mm³, τ = 5 MPa, G_Ic = 0.05, G_IIc = 0.1 N/mm
//!   │ lower block E = 1e6  │ H
//!   └──────────────────────┘ clamped
//! ```
use serde::Serialize;

use crate::cohesive::{BilinearLaw, CohesiveLaw, CohesiveParams, LawState};
use crate::error::BulkError;
use crate::geometry::{uniform_coordinates, Body, Edge, ParticleSet};
use crate::material::Elastic;
use crate::par::Par;
use crate::solver::{run, CohesiveLine, CondensedModel, Coupling, LoadOutput, RunError, RunStats, SteppingParams};
use crate::weak_form::{ComponentBc, EdgeCondition, ElasticModel, MlpgParams, ModelSpec};

/// The law of §4.2 in the units of DESIGN.md ([`CohesiveParams::PATCH_TEST`]).
pub fn patch_law_params() -> CohesiveParams {
    CohesiveParams::PATCH_TEST
}

/// Result of one loading direction.
#[derive(Clone, Debug, Serialize)]
pub struct PatchCurve {
    /// 1 (normal) or 2 (tangential).
    pub mode: u8,
    /// Mean separation in the loading direction per step \[mm\].
    pub separation_mm: Vec<f64>,
    /// Reaction per unit area from the solver \[MPa\].
    pub traction_mpa: Vec<f64>,
    /// The law at the same separations (monotonic history) \[MPa\].
    pub law_mpa: Vec<f64>,
    /// max |traction − law| / τ_cr over all steps.
    pub max_rel_error: f64,
    /// Displacement of the top face per step \[mm\].
    pub opening_mm: Vec<f64>,
    /// The solver's statistics.
    #[serde(skip)]
    pub stats: RunStats,
    /// Steps taken under separation (path-following) control.
    pub path_controlled_steps: usize,
}

/// Runs the patch test of §4.2 in `mode` (1 or 2) with `steps` equal steps to 1.2 v_f.
pub fn run_cohesive_patch(mode: u8, steps: usize, par: Par) -> Result<PatchCurve, RunError> {
    patch(
        mode,
        STIFF_BLOCK,
        0.5,
        &patch_stepping(mode, steps),
        PatchBase::Block,
        par,
    )
}

/// The patch test of §4.2 with the upper block bonded to a clamped rigid base instead of a
/// second block ([`Coupling::RigidBase`]: δ = u of the block), `steps` equal steps to 1.2 v_f.
pub fn run_cohesive_patch_on_rigid_base(mode: u8, steps: usize, par: Par) -> Result<PatchCurve, RunError> {
    patch(
        mode,
        STIFF_BLOCK,
        0.5,
        &patch_stepping(mode, steps),
        PatchBase::Rigid,
        par,
    )
}

/// The §4.2 blocks: stiff, so that the separation is the load-line displacement.
const STIFF_BLOCK: Elastic = Elastic { e: 1e6, nu: 0.33 };

/// `steps` equal steps to 1.2 v_f of the patch law in `mode`.
fn patch_stepping(mode: u8, steps: usize) -> SteppingParams {
    let p = patch_law_params();
    let vf = if mode == 1 {
        2.0 * p.g_ic / p.tau_i
    } else {
        2.0 * p.g_iic / p.tau_ii
    };
    SteppingParams::new(1.2 * vf, steps)
}

/// The patch test with blocks of material `block` and height `h` \[mm\] each, under
/// `stepping` (compliant blocks store more energy than the interface can dissipate after
/// the peak: the response snaps back and needs path following).
pub fn run_cohesive_patch_with(
    mode: u8,
    block: Elastic,
    h: f64,
    stepping: &SteppingParams,
    par: Par,
) -> Result<PatchCurve, RunError> {
    patch(mode, block, h, stepping, PatchBase::Block, par)
}

/// What the upper block is bonded to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PatchBase {
    /// A second block of the same material below the line, clamped at its bottom.
    Block,
    /// A clamped rigid base.
    Rigid,
}

fn patch(
    mode: u8,
    block: Elastic,
    h: f64,
    stepping: &SteppingParams,
    base: PatchBase,
    par: Par,
) -> Result<PatchCurve, RunError> {
    let l = 2.0;
    let xs = uniform_coordinates(0.0, l, 11)?;
    // Lateral edges are rollers across the loading direction (mode I: u₁ = 0, t₂ = 0;
    // mode II: u₂ = 0, t₁ = 0), so that the exact field is uniform along x₁ and linear in x₂
    // in each block: the MLPG patch test then makes any error the cohesive coupling's own.
    let lateral = || {
        if mode == 1 {
            [ComponentBc::displacement(0.0), ComponentBc::traction(0.0)]
        } else {
            [ComponentBc::traction(0.0), ComponentBc::displacement(0.0)]
        }
    };
    let make = |y: [f64; 2], top: bool| -> Result<ElasticModel, BulkError> {
        let body = Body::rectangle([0.0, l], y, block)?;
        let particles = ParticleSet::tensor(&xs, &uniform_coordinates(y[0], y[1], 6)?)?;
        let mut boundary = vec![
            EdgeCondition::whole(&body, Edge::Left, lateral()),
            EdgeCondition::whole(&body, Edge::Right, lateral()),
        ];
        boundary.push(if top {
            let load = |c: u8| {
                if c == mode {
                    ComponentBc::displacement(1.0)
                } else {
                    ComponentBc::displacement(0.0)
                }
            };
            EdgeCondition::whole(&body, Edge::Top, [load(2), load(1)])
        } else {
            EdgeCondition::whole(
                &body,
                Edge::Bottom,
                [ComponentBc::displacement(0.0), ComponentBc::displacement(0.0)],
            )
        });
        ElasticModel::build(
            ModelSpec {
                body,
                particles,
                params: MlpgParams::default(),
                boundary,
                body_force: None,
            },
            par,
        )
    };
    let (bodies, coupling) = match base {
        PatchBase::Block => (
            vec![make([0.0, h], true)?, make([-h, 0.0], false)?],
            Coupling::TwoBodies { upper: 0, lower: 1 },
        ),
        PatchBase::Rigid => (vec![make([0.0, h], true)?], Coupling::RigidBase { body: 0 }),
    };
    // Segment ends at every multiple of 0.05 mm include the subdomain edges x_I ± 0.75·0.2 of
    // the particles, and 3 Gauss points integrate the quartic test functions exactly.
    let breaks = uniform_coordinates(0.0, l, 41)?;
    let line = CohesiveLine {
        y: 0.0,
        nodes: breaks,
        sub_segments: 1,
        points_per_segment: 3,
        coupling,
    };
    let component = if mode == 1 { 1 } else { 0 };
    let load = LoadOutput {
        body: 0,
        component,
        edge: Edge::Top,
        range: [0.0, l],
    };
    let arm = crate::solver::LoadArm {
        output: load,
        sign: 1.0,
        displacement_per_lambda: 1.0,
    };
    let model = CondensedModel::new(bodies, line, vec![arm], 1.0, 1.0, par)?;
    let p = patch_law_params();
    let law = BilinearLaw::new(p).map_err(|e| crate::error::InputError::Requirement {
        field: "patch law",
        requirement: "valid",
        value: e.to_string(),
    })?;
    let curve = run(&model, &law, stepping)?;
    let c = if mode == 1 { 0 } else { 1 };
    let mut state = LawState::INTACT;
    let (mut sep, mut num, mut exact, mut err) = (Vec::new(), Vec::new(), Vec::new(), 0.0f64);
    for pt in &curve.points {
        let s = pt.mean_separation_mm;
        let r = law.respond(s, state);
        state = r.state;
        // The top-face resultant acts on the upper block: t = +τ (it pulls the interface open).
        let t = pt.load_n / l;
        sep.push(s[c]);
        num.push(t);
        exact.push(r.traction[c]);
        err = err.max((t - r.traction[c]).abs() / if mode == 1 { p.tau_i } else { p.tau_ii });
    }
    Ok(PatchCurve {
        mode,
        separation_mm: sep,
        traction_mpa: num,
        law_mpa: exact,
        max_rel_error: err,
        opening_mm: curve.points.iter().map(|p| p.opening_mm).collect(),
        stats: curve.stats,
        path_controlled_steps: curve.points.iter().filter(|p| p.path_controlled).count(),
    })
}
