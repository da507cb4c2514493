//! # czm-fit
//!
//! Cohesive-zone parameter identification for adhesive DCB joints (SSPH/MLPG meshless method).
#![warn(missing_docs)]

pub mod par;
pub mod plot;
