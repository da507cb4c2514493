//! The a-posteriori discretization check of a forward run (`simulate`, and a fit at its
//! optimum): the same run on the config's coarser level ([`DcbConfig::coarser_level`],
//! every spacing × 1.5) and the Richardson estimate of [`discretization_error`].
use std::borrow::Borrow;
use std::fmt::Display;

use serde::Serialize;

use crate::analysis::{discretization_error, DiscretizationError};
use crate::solver::Curve;
use crate::specimen::{DcbConfig, COARSE_RATIO, SQUARE_PEAK_ORDER};

/// What the check found, for `summary.json` and `fit.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DiscretizationCheck {
    /// The estimate (None when the coarser level did not give a comparable curve).
    pub estimate: Option<DiscretizationError>,
    /// Why there is no estimate, or that it exceeds the tolerance.
    pub warning: Option<String>,
}

/// Checks `fine`, the curve of `cfg`, against `coarse_run` of the same law on
/// `cfg.coarser_level()`, at the tolerance of `cfg`'s discretization.
pub(crate) fn check_discretization<C: Borrow<Curve>, E: Display>(
    cfg: &DcbConfig,
    fine: &Curve,
    coarse_run: impl FnOnce(&DcbConfig) -> Result<C, E>,
) -> DiscretizationCheck {
    let tolerance = cfg.discretization.tolerance;
    match coarse_run(&cfg.coarser_level()) {
        Ok(coarse) => match discretization_error(fine, coarse.borrow(), COARSE_RATIO, SQUARE_PEAK_ORDER, tolerance) {
            Some(estimate) => DiscretizationCheck {
                warning: estimate.warning(),
                estimate: Some(estimate),
            },
            None => DiscretizationCheck {
                estimate: None,
                warning: Some("no discretization-error estimate: the coarser level's curve has no peak or does not overlap the run".into()),
            },
        },
        Err(e) => DiscretizationCheck {
            estimate: None,
            warning: Some(format!(
                "no discretization-error estimate: the same run on spacings × {COARSE_RATIO} failed ({e})"
            )),
        },
    }
}
