//! Analysis of simulated curves, above the solver and the reduction: the CBT mode mixity
//! of a curve's arm loads (Eqs. 3.1–3.4, reduced exactly as a test record would be) and
//! its comparison with the cohesive zone's own mode split and with A.14; and the
//! calibration of a specimen from a record's initial compliance; the bias of the linear arm
//! at large openings (`large_opening.rs`) and the map of its curves onto the elastica
//! (`elastica_arms.rs`); the prediction band of a curve from the law's and the modulus'
//! uncertainty and the scatter of replicate specimens (`band.rs`, with Student's t of
//! `student_t.rs`).
mod band;
mod calibration;
mod cbt;
mod discretization;
mod elastica_arms;
mod large_opening;
mod mixity;
mod student_t;

pub use band::{prediction_band, BandPoint, BandSources, PredictionBand, BAND_OPENINGS, Z_95};
pub use calibration::{
    calibrate, initial_line, Calibration, CalibrationError, CalibrationStep, CalibrationTarget, InitialLine,
    CALIBRATION_TOLERANCE, CALIBRATION_WINDOW,
};
pub use cbt::{curve_mixity, CurveMixity, DeltaSource, StepMixity};
pub use discretization::{discretization_error, DiscretizationError};
pub use elastica_arms::{onto_elastica, ElasticaArms, ELASTICA_M_MAX};
pub use large_opening::{astm_d5528_f, elastic_bias, propagation_bias, LargeOpening, LARGE_OPENING_TOLERANCE};
pub use mixity::{tip_mixity_deg, MixitySummary, GROWTH_WINDOW_MM};
pub use student_t::t_95;
