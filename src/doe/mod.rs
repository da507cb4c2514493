//! Identification of law parameters — (τ_cr, K₀) of the paper by default, any k = 2…5 of a
//! law's parameters by name: central composite design, quadratic response surface (Eq. 5.1)
//! of the objective (Eq. 5.2), sequential RSM and an argmin refinement (§5.1).
//!
//! ```text
//! coded x = (x₁…x_k) ↔ natural p (e.g. τ_cr, K₀):  τ = τ_c + x₁ Δτ,  ln K₀ = ln K_c + x₂ ln ΔK
//! Y(x) ≈ β₀ + β₁x₁ + β₂x₂ + β₁₁x₁² + β₂₂x₂² + β₁₂x₁x₂   (5.1; k terms of each kind in general)
//! Y = λ E_f + (1 − λ) E_p,  E_f = ‖f_exp − f_num‖/‖f_exp‖,  E_p = |P_exp − P_num|/P_exp   (5.2)
//! ```
//! The driver knows the forward model only through [`ForwardModel`].
mod design;
mod driver;
mod fit_quality;
mod forward;
mod mode2;
mod objective;
mod params;
mod refine;
mod run_store;
#[cfg(test)]
mod stand_in;
mod starts;
mod surface;
mod uncertainty;

pub use design::{quadratic_terms, Ccd, CcdKind, Core, Factor, Region, Scale, FACTORS, K0_I, TAU_I};
pub use driver::{
    fit, sweep, CachedRun, DesignFailure, DesignPoint, FitError, FitOptions, FitResult, Optimum, PointError, RunCache,
    DEFAULT_LAMBDA, MAX_POINTS, PULL_MARGIN,
};
pub use fit_quality::{fit_quality, FitQuality, Propagation};
pub use forward::{config_law, DcbMode2Forward, ForwardModel, ModeIForward};
pub use mode2::{fit_mode2, nearly_linear_range, LinearRange, Mode2Evaluation, Mode2Fit, Mode2Forward, Mode2Options};
pub use objective::{check_lambda, check_lambdas, record_noise, ObjectiveParts, Residuals, TargetCurve};
pub use params::{significant, symbol_and_unit, ParamVector};
pub use refine::{Derivatives, GaussNewtonReport, Prior, Refinement, Target, FD_STEP};
pub use run_store::{
    canonical_bytes, canonical_model, default_dir, hex_digest, run_key, RunStore, RunStoreChoice, CACHE_ENV,
    DEFAULT_MAX_BYTES, EVICT_EVERY, STORE_FORMAT,
};
pub use starts::{halton_screen, RefinementStart, MAX_STARTS, MIN_START_DISTANCE, SCREEN_RUNS_PER_FACTOR};
pub use surface::{has_full_column_rank, model_matrix, quadratic_row, Canonical, QuadraticSurface, StationaryKind};
pub use uncertainty::{
    chi2_99, with_noise, ParameterUncertainty, RecordAgreement, RecordNoise, Uncertainty, UncertaintyBasis, CHI2_1_95,
    MAX_RECENTRING, PROFILE_REACH, PROFILE_TOLERANCE, RECENTRE_TOLERANCE,
};
