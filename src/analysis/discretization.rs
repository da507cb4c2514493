//! The a-posteriori estimate of a forward run's discretization error from the same run on a
//! coarser level (every spacing × r), by Richardson extrapolation at the order p of the
//! particle family:
//!
//! ```text
//! P_exact ≈ P_h + (P_h − P_rh) / (r^p − 1)
//! peak error of the run   ≈ −(P_h − P_rh) / (r^p − 1) / P_exact
//! E_f of the run (Eq. 5.2) ≈ E_f(P_h against P_rh) / (r^p − 1)
//! ```
//!
//! The second line holds pointwise along the curve, so the misfit of Eq. 5.2 scales the same
//! way. The estimate is as good as the assumption that both levels are in the asymptotic
//! range of one order; a coarse level outside it (an estimate much larger than the
//! tolerance) errs on the side of caution.
use serde::Serialize;

use crate::solver::{relative_load_misfit, Curve};

/// Displacements at which the two curves are compared (those of Eq. 5.2 in the fits).
const MISFIT_POINTS: usize = 100;

/// The estimated discretization error of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DiscretizationError {
    /// Ratio r of the coarser level's spacings.
    pub coarse_ratio: f64,
    /// Order p assumed in the extrapolation.
    pub order: f64,
    /// Peak load of the run and of the coarser level \[N\].
    pub peak_n: f64,
    /// Peak load of the coarser level \[N\].
    pub coarse_peak_n: f64,
    /// Estimated relative error of the run's peak (signed: positive = too high).
    pub peak_rel_error: f64,
    /// Estimated E_f (Eq. 5.2) of the run against the converged curve.
    pub e_f: f64,
    /// The tolerance asked for, if any.
    pub tolerance: Option<f64>,
    /// Whether |peak error| and E_f are within the tolerance (None without a tolerance).
    pub within_tolerance: Option<bool>,
}

impl DiscretizationError {
    /// The warning when the estimate exceeds the tolerance, naming what to do.
    pub fn warning(&self) -> Option<String> {
        (self.within_tolerance == Some(false)).then(|| {
            format!(
                "estimated discretization error {:+.3} % in the peak, E_f {:.4} (from the same run on spacings × {}), \
                 beyond the tolerance {:.1e}: refine the spacings or give a smaller discretization.tolerance",
                100.0 * self.peak_rel_error,
                self.e_f,
                self.coarse_ratio,
                self.tolerance.unwrap_or(f64::NAN)
            )
        })
    }
}

/// The estimate of `fine`'s discretization error from `coarse`, the same run on spacings
/// × `ratio`, at order `order`; checked against `tolerance` when given. None when either
/// curve has no peak or the curves do not overlap.
pub fn discretization_error(
    fine: &Curve,
    coarse: &Curve,
    ratio: f64,
    order: f64,
    tolerance: Option<f64>,
) -> Option<DiscretizationError> {
    let factor = ratio.powf(order) - 1.0;
    let (p_h, p_rh) = (fine.peak()?.load_n, coarse.peak()?.load_n);
    let p_exact = p_h + (p_h - p_rh) / factor;
    let fine_points: Vec<(f64, f64)> = fine.points.iter().map(|q| (q.opening_mm, q.load_n)).collect();
    let e_f = relative_load_misfit(&fine_points, coarse, MISFIT_POINTS)? / factor;
    let peak_rel_error = (p_h - p_exact) / p_exact;
    Some(DiscretizationError {
        coarse_ratio: ratio,
        order,
        peak_n: p_h,
        coarse_peak_n: p_rh,
        peak_rel_error,
        e_f,
        tolerance,
        within_tolerance: tolerance.map(|t| peak_rel_error.abs() <= t && e_f <= t),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::CurvePoint;

    /// A curve P(δ) = f(δ) at openings 0..=1.
    fn curve(f: impl Fn(f64) -> f64) -> Curve {
        let points = (0..=200)
            .map(|i| {
                let d = i as f64 / 200.0;
                CurvePoint {
                    opening_mm: d,
                    load_n: f(d),
                    ..CurvePoint::unloaded(50.0)
                }
            })
            .collect();
        Curve {
            points,
            ..Curve::default()
        }
    }

    #[test]
    fn richardson_recovers_the_exact_curve_of_a_pure_power_error() {
        // P_h = P (1 + C h^p): with h = 1 and r h = 1.5 at p = 3 the estimate is exact
        let exact = |d: f64| 100.0 * d * (1.0 - d);
        let (c, p, r): (f64, f64, f64) = (-2e-3, 3.0, 1.5);
        let fine = curve(|d| exact(d) * (1.0 + c));
        let coarse = curve(|d| exact(d) * (1.0 + c * r.powf(p)));
        let e = discretization_error(&fine, &coarse, r, p, Some(1e-3)).unwrap();
        assert!((e.peak_rel_error - c).abs() < 1e-12, "{e:?}");
        // E_f of the fine curve against the exact one is |c| (a uniform relative error); the
        // estimate normalizes by the fine curve instead of the exact one: |c| / (1 + c)
        assert!((e.e_f - c.abs() / (1.0 + c)).abs() < 1e-12, "{e:?}");
        assert_eq!(e.within_tolerance, Some(false));
        assert!(e.warning().unwrap().contains("beyond the tolerance"));
        let ok = discretization_error(&fine, &coarse, r, p, Some(3e-3)).unwrap();
        assert_eq!(ok.within_tolerance, Some(true));
        assert!(ok.warning().is_none());
        assert_eq!(
            discretization_error(&fine, &coarse, r, p, None)
                .unwrap()
                .within_tolerance,
            None
        );
    }
}
