//! Specimens: the DCB config and its builders (the condensed SSPH model with graded
//! particles, any displacement ratio R, the vise clamp, an optional adhesive layer; the
//! beam model of the same config), and the verification cases built from closed-form
//! displacement fields.
//!
//! ```text
//! DCB:          TOML config ─► DcbConfig::validate ─► build (CondensedModel) | build_beam (BeamModel)
//! manufactured: given u(x):  ε = sym ∇u,  σ = D ε,  b = −div σ  (A.18),  t̄ = σ n on Γ_t,  ū = u on Γ_u
//! ```
mod dcb;
mod dcb_build;
mod fields;
mod manufactured;
mod spacing;

pub(crate) use dcb::{exactly_two, exactly_two_if_given};
pub use dcb::{
    AdhesiveLayer, ArmKinematics, DcbCohesive, DcbConfig, DcbDiscretization, DcbGeometry, Kinematics, LawFamily,
};
pub use dcb_build::graded_line;
pub use fields::{BimaterialField, ExactField, MmsBeamField, QuadraticField};
pub use manufactured::{manufactured_spec, ManufacturedCase};
pub use spacing::{
    check_tolerance, parse_dcb_config, process_zone_length, ToleranceSpacing, COARSE_RATIO, SQUARE_PEAK_ORDER,
    TOLERANCE_RANGE,
};
