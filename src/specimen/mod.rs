//! Builders of the paper's verification cases from closed-form displacement fields.
//!
//! ```text
//! given u(x):  ε = sym ∇u,  σ = D ε,  b = −div σ  (A.18),  t̄ = σ n on Γ_t,  ū = u on Γ_u
//! ```
mod dcb;
mod fields;
mod manufactured;

pub use dcb::{graded_line, AdhesiveLayer, DcbCohesive, DcbConfig, DcbDiscretization, DcbGeometry};
pub use fields::{BimaterialField, ExactField, MmsBeamField, QuadraticField};
pub use manufactured::{manufactured_spec, ManufacturedCase};
