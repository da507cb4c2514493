//! Verification studies: the manufactured solution of §4.1 with convergence rates, and the
//! error measures they share.
mod errors;
mod mms;

pub use errors::{relative_l2_errors, FieldErrors};
pub use mms::{
    convergence_rates, default_grids, run_mms_level, run_mms_study, run_sensitivity, sensitivity_variations,
    ConvergenceRate, MmsLevel, MmsProfiles, MmsStudy, SensitivityRow, ERROR_CELLS, HALVING_CHAIN, PAPER_GRIDS,
};
