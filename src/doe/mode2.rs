//! Mode II identification (§5.2): K₀_II fixed, G_IIc given, τ_II by minimizing E_f of
//! Eq. 5.2 over the nearly linear part of the top-arm curve F₁(δ₁).
//!
//! ```text
//! k_init      = least-squares slope through the origin of the records with F ≤ 0.2 F_max
//! secant      = F/δ₁ of the record smoothed by a running mean over ±3 records
//! fit range   = records up to the first of: the peak load, the first record (past 0.2 F_max)
//!               whose smoothed secant falls below (1 − drop) k_init     (drop = 0.05)
//! E_f(τ_II)   = Eq. 5.2 over the fit range, computed load at δ₁ from the first branch that
//!               reaches it (after a snap-back, the lower branch, as displacement control sees it)
//! search      = E_f on a grid of τ_II over the bounds (parallel runs), then Brent's method
//!               (argmin) inside the grid interval around the best grid point
//! interval    = 95 % profile-likelihood interval: the τ_II whose sum of squared residuals is
//!               within χ²₁(0.95) = 3.84 noise variances of the minimum, the variance estimated
//!               from the minimum itself: E_f ≤ E_min √(1 + 3.84/(m − 1)), m records in range;
//!               its edges by bisection between evaluated points (an edge at a bound is open)
//! ```
//! **Identifiability.** A record that stays linear to its end constrains τ_II from below only
//! (a smaller τ_II makes the model peak, or snap back, inside the range); above the true value
//! the model is as linear as the record and E_f is flat up to noise. The minimizer is then a
//! noise fit anywhere in the valley; the interval's lower edge is the smallest τ_II the record
//! supports and is the meaningful figure. Both are reported.
//! The paper's DCB in mode II is linear up to about 98 % of its secant stiffness at the peak
//! (then it snaps back), so "nearly linear" is most of the pre-peak record; a record that
//! bends earlier (plasticity, which the model does not have) is cut where it has softened by
//! `drop`. τ_II must keep the bilinear law valid: τ_II < √(2 G_IIc K₀_II).
use crate::par::{map_indexed, Par};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentOpt;
use serde::Serialize;

use super::objective::TargetCurve;
use crate::error::InputError;
use crate::solver::{Curve, RunError};

/// Options of the mode II fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Mode2Options {
    /// Search interval of τ_II \[MPa\] (clipped to the valid law). Requirement: 0 < lo < hi.
    pub tau_bounds: [f64; 2],
    /// Relative secant-stiffness drop that ends the nearly linear part. Requirement: (0, 0.5).
    pub secant_drop: f64,
    /// Points of the grid scan. Requirement: ≥ 3.
    pub grid: usize,
    /// Points of the E_f sum. Requirement: ≥ 10.
    pub n_points: usize,
    /// Brent iterations. Requirement: ≥ 1.
    pub max_iterations: u64,
}

impl Default for Mode2Options {
    fn default() -> Self {
        Self {
            tau_bounds: [10.0, 80.0],
            secant_drop: 0.05,
            grid: 8,
            n_points: 100,
            max_iterations: 30,
        }
    }
}

/// The nearly linear part of a mode II record.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LinearRange {
    /// Initial stiffness k_init \[N/mm\].
    pub k_init_n_per_mm: f64,
    /// Last δ₁ of the range \[mm\].
    pub end_delta1_mm: f64,
    /// Records in the range.
    pub records: usize,
    /// Why it ends: `peak` or `secant drop`.
    pub ended_by: &'static str,
}

/// The nearly linear part of `record` ((δ₁, F₁), increasing δ₁) by the module's rule.
///
/// # Errors
/// [`InputError`] for fewer than 10 records, a non-increasing δ₁, no positive load, or a
/// range of fewer than 10 records.
pub fn nearly_linear_range(record: &[(f64, f64)], drop: f64) -> Result<LinearRange, InputError> {
    InputError::require(drop > 0.0 && drop < 0.5, "secant_drop", "0 < drop < 0.5", drop)?;
    let exp = TargetCurve::new(record.to_vec())?;
    let pts = &exp.points;
    let f_max = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let low: Vec<&(f64, f64)> = pts.iter().filter(|p| p.0 > 0.0 && p.1 <= 0.2 * f_max).collect();
    InputError::require(
        low.len() >= 3,
        "experiment",
        "at least 3 records below 20 % of the peak load (for the initial stiffness)",
        low.len(),
    )?;
    let k_init = low.iter().map(|p| p.0 * p.1).sum::<f64>() / low.iter().map(|p| p.0 * p.0).sum::<f64>();
    let peak = pts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map_or(0, |(k, _)| k);
    let smoothed_secant = |k: usize| {
        let (lo, hi) = (k.saturating_sub(3), (k + 4).min(pts.len()));
        let w = &pts[lo..hi];
        w.iter().map(|p| p.1).sum::<f64>() / w.iter().map(|p| p.0).sum::<f64>()
    };
    let drop_at = (0..=peak).find(|&k| pts[k].1 > 0.2 * f_max && smoothed_secant(k) < (1.0 - drop) * k_init);
    let (end, ended_by) = match drop_at {
        Some(k) => (k, "secant drop"),
        None => (peak, "peak"),
    };
    InputError::require(
        end + 1 >= 10,
        "experiment",
        "at least 10 records in the nearly linear part",
        end + 1,
    )?;
    Ok(LinearRange {
        k_init_n_per_mm: k_init,
        end_delta1_mm: pts[end].0,
        records: end + 1,
        ended_by,
    })
}

/// One evaluation of the objective.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mode2Evaluation {
    /// τ_II \[MPa\].
    pub tau_ii_mpa: f64,
    /// E_f over the fit range (NaN when the run failed).
    pub e_f: f64,
    /// The run's error, if it failed.
    pub error: Option<String>,
}

/// Result of the mode II fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mode2Fit {
    /// Fitted τ_II \[MPa\].
    pub tau_ii_mpa: f64,
    /// E_f at the fitted τ_II.
    pub e_f: f64,
    /// The fit range.
    pub range: LinearRange,
    /// Search interval actually used \[MPa\].
    pub tau_bounds: [f64; 2],
    /// 95 % profile-likelihood interval of τ_II \[MPa\] (module doc).
    pub interval_95_mpa: [f64; 2],
    /// Whether each interval edge sits at a search bound (the data do not close it).
    pub interval_open: [bool; 2],
    /// The grid scan, then Brent's and the interval's evaluations, in order.
    pub evaluations: Vec<Mode2Evaluation>,
}

/// A mode II forward model: the curve (with δ₁ and F₁) for a τ_II, up to δ₁ = `end` \[mm\].
pub trait Mode2Forward: Sync {
    /// The curve for `tau_ii` \[MPa\] up to the top-arm displacement `end_delta1_mm`.
    fn simulate(&self, tau_ii: f64, end_delta1_mm: f64) -> Result<Curve, RunError>;
    /// Largest τ_II of a valid law, √(2 G_IIc K₀_II) \[MPa\].
    fn tau_ii_limit(&self) -> f64;
}

struct Objective<'a, M: Mode2Forward> {
    model: &'a M,
    exp: &'a TargetCurve,
    end: f64,
    n: usize,
}

impl<M: Mode2Forward> Objective<'_, M> {
    fn evaluate(&self, tau: f64) -> Mode2Evaluation {
        let result = self
            .model
            .simulate(tau, self.end)
            .map_err(|e| e.to_string())
            .and_then(|c| {
                let num: Vec<(f64, f64)> = c.points.iter().map(|p| (p.delta1_mm, p.load_n)).collect();
                self.exp.compare_points(&num, self.n).map_err(|e| e.to_string())
            });
        match result {
            Ok(parts) => Mode2Evaluation {
                tau_ii_mpa: tau,
                e_f: parts.e_f,
                error: None,
            },
            Err(e) => Mode2Evaluation {
                tau_ii_mpa: tau,
                e_f: f64::NAN,
                error: Some(e),
            },
        }
    }
}

/// Brent's cost: E_f, with failed runs as +∞ so that the search moves away from them.
struct BrentCost<'a, 'b, M: Mode2Forward> {
    objective: &'a Objective<'b, M>,
    log: std::sync::Mutex<Vec<Mode2Evaluation>>,
}

impl<M: Mode2Forward> CostFunction for BrentCost<'_, '_, M> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, tau: &f64) -> Result<f64, argmin::core::Error> {
        let e = self.objective.evaluate(*tau);
        let y = if e.e_f.is_finite() { e.e_f } else { f64::INFINITY };
        self.log
            .lock()
            .map_err(|_| argmin::core::Error::msg("poisoned log"))?
            .push(e);
        Ok(y)
    }
}

/// Fits τ_II to the mode II record `record` ((δ₁, F₁), increasing δ₁) by the module's rule.
///
/// # Errors
/// [`InputError`] for bad options or records, or when every grid run fails.
pub fn fit_mode2<M: Mode2Forward>(
    model: &M,
    record: &[(f64, f64)],
    opts: &Mode2Options,
) -> Result<Mode2Fit, InputError> {
    let [lo, hi] = opts.tau_bounds;
    InputError::require(
        lo > 0.0 && hi > lo,
        "tau_bounds",
        "0 < lo < hi [MPa]",
        format!("{lo}, {hi}"),
    )?;
    InputError::require(opts.grid >= 3, "grid", "≥ 3", opts.grid)?;
    InputError::require(
        (10..=super::driver::MAX_POINTS).contains(&opts.n_points),
        "n_points",
        "10 ≤ n ≤ 100000",
        opts.n_points,
    )?;
    InputError::require(opts.max_iterations >= 1, "max_iterations", "≥ 1", opts.max_iterations)?;
    let limit = 0.99 * model.tau_ii_limit();
    InputError::require(
        lo < limit,
        "tau_bounds",
        "a lower bound below √(2 G_IIc K₀_II) (the bilinear law needs v_f > v₀)",
        format!("{lo} ≥ {limit:.3}"),
    )?;
    let hi = hi.min(limit);
    let range = nearly_linear_range(record, opts.secant_drop)?;
    let exp = TargetCurve::new(record[..range.records].to_vec())?;
    let objective = Objective {
        model,
        exp: &exp,
        end: range.end_delta1_mm,
        n: opts.n_points,
    };
    let grid: Vec<f64> = (0..opts.grid)
        .map(|k| lo + (hi - lo) * k as f64 / (opts.grid - 1) as f64)
        .collect();
    let mut evaluations: Vec<Mode2Evaluation> =
        map_indexed(grid.len(), Par::default(), |k| objective.evaluate(grid[k]));
    let best = (0..grid.len())
        .filter(|&k| evaluations[k].e_f.is_finite())
        .min_by(|&a, &b| evaluations[a].e_f.total_cmp(&evaluations[b].e_f))
        .ok_or_else(|| InputError::Requirement {
            field: "mode II fit",
            requirement: "at least one successful forward run on the τ_II grid",
            value: evaluations.first().and_then(|e| e.error.clone()).unwrap_or_default(),
        })?;
    let bracket = [grid[best.saturating_sub(1)], grid[(best + 1).min(grid.len() - 1)]];
    let cost = BrentCost {
        objective: &objective,
        log: std::sync::Mutex::new(Vec::new()),
    };
    let tol = 1e-4 * bracket[1];
    let solver = BrentOpt::new(bracket[0], bracket[1]).set_tolerance(1e-8, tol);
    let brent = Executor::new(cost, solver)
        .configure(|s| s.max_iters(opts.max_iterations))
        .run();
    let (mut tau, mut e_f) = (grid[best], evaluations[best].e_f);
    if let Ok(res) = brent {
        if let (Some(&t), y) = (res.state().get_best_param(), res.state().get_best_cost()) {
            if y.is_finite() && y <= e_f {
                (tau, e_f) = (t, y);
            }
        }
        let log = res.problem.problem.map(|c| c.log.into_inner().unwrap_or_default());
        evaluations.extend(log.unwrap_or_default());
    }
    let threshold = e_f * (1.0 + 3.84 / (range.records as f64 - 1.0)).sqrt();
    let mut edge = |toward: f64| -> (f64, bool) {
        // the evaluated point beyond which E_f first exceeds the threshold, on this side
        let inside = |e: &Mode2Evaluation| e.e_f.is_finite() && e.e_f <= threshold;
        let beyond = |t: f64| (t - tau) * (toward - tau) > 0.0;
        let outside = evaluations
            .iter()
            .filter(|e| beyond(e.tau_ii_mpa) && !inside(e))
            .map(|e| e.tau_ii_mpa)
            .min_by(|a, b| (a - tau).abs().total_cmp(&(b - tau).abs()));
        let Some(mut out) = outside else {
            return (toward, true);
        };
        let mut inn = evaluations
            .iter()
            .filter(|e| inside(e) && (e.tau_ii_mpa - tau) * (out - e.tau_ii_mpa) >= 0.0)
            .map(|e| e.tau_ii_mpa)
            .min_by(|a, b| (a - out).abs().total_cmp(&(b - out).abs()))
            .unwrap_or(tau);
        for _ in 0..INTERVAL_BISECTIONS {
            let mid = 0.5 * (inn + out);
            let e = objective.evaluate(mid);
            if inside(&e) {
                inn = mid;
            } else {
                out = mid;
            }
            evaluations.push(e);
        }
        (inn, false)
    };
    let (lower, lower_open) = edge(lo);
    let (upper, upper_open) = edge(hi);
    Ok(Mode2Fit {
        tau_ii_mpa: tau,
        e_f,
        range,
        tau_bounds: [lo, hi],
        interval_95_mpa: [lower, upper],
        interval_open: [lower_open, upper_open],
        evaluations,
    })
}

/// Bisections per interval edge: the grid spacing / 2⁶ (about 0.1 MPa on the default grid).
const INTERVAL_BISECTIONS: usize = 6;

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(k: f64, n: usize, bend_from: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let d = 0.1 * i as f64;
                let excess = (d - bend_from).max(0.0);
                (d, k * d - 40.0 * excess * excess)
            })
            .collect()
    }

    #[test]
    fn linear_range_ends_at_the_peak_or_where_the_secant_has_dropped() {
        let linear = ramp(100.0, 50, f64::INFINITY);
        let r = nearly_linear_range(&linear, 0.05).unwrap();
        assert!((r.k_init_n_per_mm - 100.0).abs() < 1e-9);
        assert_eq!((r.records, r.ended_by), (50, "peak"));
        // bending from δ = 2: the secant k − 40 (d − 2)²/d falls 5 % below k at
        // 8 (d − 2)² = d, d = 2.566 (the running mean over ±3 records moves it by about a record)
        let bent = ramp(100.0, 50, 2.0);
        let r = nearly_linear_range(&bent, 0.05).unwrap();
        assert_eq!(r.ended_by, "secant drop");
        assert!((r.end_delta1_mm - 2.566).abs() < 0.15, "{}", r.end_delta1_mm);
        assert!(nearly_linear_range(&bent, 0.7).is_err());
        assert!(nearly_linear_range(&bent[..8], 0.05).is_err());
    }

    /// A stand-in forward model with a known τ: F = 100 δ − 100 δ³/τ² (softening that starts
    /// later for a larger τ, as in the DCB).
    struct Toy;
    impl Mode2Forward for Toy {
        fn simulate(&self, tau: f64, end: f64) -> Result<Curve, RunError> {
            let mut c = Curve::default();
            for i in 0..=200 {
                let d = end * 1.01 * i as f64 / 200.0;
                c.points.push(crate::solver::CurvePoint {
                    delta1_mm: d,
                    load_n: 100.0 * d - 100.0 * d.powi(3) / (tau * tau),
                    ..crate::solver::CurvePoint::unloaded(0.0)
                });
            }
            Ok(c)
        }
        fn tau_ii_limit(&self) -> f64 {
            70.0
        }
    }

    #[test]
    fn fit_recovers_the_toy_parameter_and_refuses_bad_bounds() {
        let record: Vec<(f64, f64)> = (0..=150)
            .map(|i| {
                let d = 0.1 * i as f64;
                (d, 100.0 * d - 100.0 * d.powi(3) / (35.0 * 35.0))
            })
            .collect();
        let fit = fit_mode2(&Toy, &record, &Mode2Options::default()).unwrap();
        // the secant 100 (1 − δ²/τ²) falls below 0.95 k_init at δ = τ √(1 − 0.95 k_init/100)
        // (7.9 mm; the running mean moves it by about a record)
        assert_eq!(fit.range.ended_by, "secant drop");
        let expected = 35.0 * (1.0 - 0.95 * fit.range.k_init_n_per_mm / 100.0).sqrt();
        assert!(
            (fit.range.end_delta1_mm - expected).abs() < 0.15,
            "{:?} vs {expected}",
            fit.range
        );
        assert!((fit.range.k_init_n_per_mm / 100.0 - 1.0).abs() < 0.005);
        // Brent's tolerance is 1e-4 of the bracket; the piecewise-linear sampling of both
        // curves (spacing ≤ 0.1 mm) biases E_f's minimum by far less
        assert!((fit.tau_ii_mpa / 35.0 - 1.0).abs() < 1e-3, "{}", fit.tau_ii_mpa);
        assert!(fit.e_f < 1e-4, "{}", fit.e_f);
        assert_eq!(fit.tau_bounds, [10.0, 0.99 * 70.0]);
        // noise-free: the interval is the set where E_f is within √(1 + 3.84/(m−1)) of ~0, a
        // tight bracket of the true value (both edges closed by the softening)
        let [a, b] = fit.interval_95_mpa;
        assert!(a <= fit.tau_ii_mpa && fit.tau_ii_mpa <= b && b - a < 0.5, "{a} {b}");
        assert_eq!(fit.interval_open, [false, false]);
        assert!(fit.evaluations.len() > Mode2Options::default().grid);
        for bad in [[5.0, 1.0], [75.0, 90.0]] {
            let opts = Mode2Options {
                tau_bounds: bad,
                ..Default::default()
            };
            assert!(fit_mode2(&Toy, &record, &opts).is_err(), "{bad:?}");
        }
    }
}
