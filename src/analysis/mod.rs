//! Analysis of simulated curves, above the solver and the reduction: the CBT mode mixity
//! of a curve's arm loads (Eqs. 3.1–3.4, reduced exactly as a test record would be) and
//! its comparison with the cohesive zone's own mode split and with A.14.
mod cbt;
mod mixity;

pub use cbt::{curve_mixity, CurveMixity, DeltaSource, StepMixity};
pub use mixity::{tip_mixity_deg, MixitySummary, GROWTH_WINDOW_MM};
