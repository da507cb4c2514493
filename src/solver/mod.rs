//! Nonlinear forward model: elastic bodies joined by a cohesive line (Eqs. A.21–A.23,
//! A.29, A.32), solved by condensation onto the line.
//!
//! ```text
//! bulk (linear, per body, assembled once):   K u = λ f₁ − C τ          C = Pᵀ W (test functions × weights on Γc)
//! separation at the line points:             v = Φ u                   (Φ: SSPH values; ×2 for the mode I mirror)
//! condensed (per geometry, once):            X = K⁻¹ C,  S = Φ X,  g₁ = Φ K⁻¹ f₁
//! per parameter set (k = K0 per unknown):    A = I + S diag(k),  M = A⁻¹ S,  h = A⁻¹ g₁
//! per load step:                             v = λ h − M r(v),   r = τ(v) − k v
//! ```
//! r vanishes at intact points (τ = K0 v, also in contact) and, once a point has failed and
//! its stiffness has been removed from A (a Sherman–Morrison update of M and h), there too.
//! Newton therefore iterates only on the process zone D (the damaged, not yet failed
//! points): (I + M_DD (T_D − diag k_D)) Δv_D = −(v_D − λ h_D + M_DD r_D), a small dense
//! system. Nothing that depends on the bulk is refactorized after the setup, and the setup
//! does not depend on (τ_cr, K₀, G_c): a new parameter set costs one dense LU of A.
//!
//! Files by concept: `params` (stepping controls), `error` (run failures), `condensed` (the
//! per-geometry setup), `interface` (the interface system of one parameter set: Newton and
//! the Woodbury fold), `dense` (its allocation-free LU), `record` (the curve point of an
//! accepted state), `controller` (the step loop shared with the beam model), `model` (the
//! [`SpecimenModel`] seam), `beam` (the Timoshenko arm on the cohesive foundation), `curve`
//! (the result).
mod beam;
mod condensed;
mod controller;
mod curve;
mod dense;
mod error;
mod interface;
mod line;
mod model;
mod params;
mod record;
mod sensitivity;

pub use beam::BeamModel;
pub use condensed::{CondensedModel, LoadArm, LoadOutput, SetupStats};
pub use curve::{
    load_on_first_branch, load_rate_on_first_branch, relative_load_misfit, relative_misfit_along, Abscissa, Curve,
    CurvePoint, CurveSensitivity, GrowthWindow, ProcessZone, RunStats,
};
pub use error::RunError;
pub use line::{CohesiveLine, Coupling};
pub use model::{run, run_with_sensitivities, SpecimenModel};
pub use params::{SteppingParams, ENERGY_TOLERANCE, PROCESS_ZONE_NODES};
