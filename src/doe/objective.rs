//! The objective of Eq. 5.2 between an experimental and a computed load–displacement curve.
//!
//! ```text
//! E_f = √Σ(f_exp − f_num)² / √Σ f_exp²   at n equally spaced openings over the experiment's range
//! E_p = |P_exp − P_num| / P_exp,  P_num the computed peak at the record's openings (below)
//! Y   = λ E_f + (1 − λ) E_p
//! ```
//! **Peak of a noisy record.** The largest sample of a record with scatter s is biased
//! upward (by about 2 s for 1.5 % noise and tens of samples near the peak: +2.2 % on the
//! shipped synthetic experiment), and E_p carries that bias straight into τ_cr. P_exp is
//! therefore the largest value of the record smoothed by local quadratic regression
//! (Savitzky–Golay, degree 2) over a window of ±3 % of the opening range around each sample
//! (at least 25 samples), and **P_num is the same smoother's largest value of the computed
//! loads at the record's openings**: a like-for-like comparison, in which the smoother's own
//! bias at a sharp peak (a quadratic through a DCB peak's corner flattens it) is the same on
//! both sides and cancels, whatever the record's length. Compared with the computed curve's
//! raw maximum, the smoothed P_exp of a 20 mm record peaking at 0.8 mm was 4.4 % low and put
//! τ_cr at −30 % (test `a_sharp_early_peak_is_compared_like_for_like`). Like for like, a
//! wider window costs no bias, and it cuts the one that remains, the noise's: the largest of
//! the smoothed values is biased up by a fraction of one smoothed value's scatter, 1.5 σ/√m
//! for m samples; with at least 25 samples (7 before) the λ = 0.5 τ_cr of 1.5 %-noise beam
//! records at 11.6 MPa, 3 seeds each, went from +6.0 % (RMS 8.3 %) to +0.3 % (2.5 %) on 200
//! samples over 1.6 peak openings and from +4.2 % (6.8 %) to −2.9 % (3.1 %) on 50 over 13
//! (records of 1000 samples: unchanged). A record without
//! scatter needs no smoothing (which would only flatten its peak): the scatter is estimated
//! from the deviations y_i − (y_{i−1} + y_{i+1})/2 (σ ≈ 1.4826·median|dev|/√1.5) and below
//! 0.1 % of the peak P_exp and P_num are the largest sample and the largest computed load.
//! The raw maximum is reported beside P_exp.
use serde::Serialize;

use crate::error::InputError;
use crate::solver::{load_on_first_branch, load_rate_on_first_branch, Curve};

/// A validated experimental curve (opening δ₁+δ₂ \[mm\], load \[N\]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetCurve {
    /// (opening, load), strictly increasing opening.
    pub points: Vec<(f64, f64)>,
    /// Smoothed peak load P_exp \[N\].
    pub peak_n: f64,
    /// Largest sample \[N\].
    pub raw_peak_n: f64,
    /// Whether `peak_n` is the smoothed peak (the record has scatter, module doc): P_num is
    /// then the same smoother's peak of the computed loads.
    pub smoothed: bool,
}

/// E_f, E_p and the peaks of one comparison.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ObjectiveParts {
    /// E_f of Eq. 5.2.
    pub e_f: f64,
    /// E_p of Eq. 5.2.
    pub e_p: f64,
    /// Computed peak load over the experiment's range, smoothed as P_exp is (module doc)
    /// \[N\].
    pub p_num: f64,
}

/// Checks the weight λ of Eq. 5.2: requirement 0 ≤ λ ≤ 1. The one check of λ: every job
/// makes it before it builds anything, and [`super::fit`] refuses the same values.
///
/// # Errors
/// [`InputError::Requirement`] naming `lambda` and the value.
pub fn check_lambda(lambda: f64) -> Result<(), InputError> {
    InputError::require((0.0..=1.0).contains(&lambda), "lambda", "0 ≤ λ ≤ 1", lambda)
}

/// Checks the λ values of a sweep: at least one, each as [`check_lambda`] has it, none
/// repeated (a repeat would fit twice and write its results over the first's).
///
/// # Errors
/// [`InputError::Requirement`] naming `lambdas` and the values.
pub fn check_lambdas(lambdas: &[f64]) -> Result<(), InputError> {
    let shown = || format!("{lambdas:?}");
    InputError::require(!lambdas.is_empty(), "lambdas", "at least one λ", shown())?;
    lambdas.iter().try_for_each(|&l| check_lambda(l))?;
    let mut sorted = lambdas.to_vec();
    sorted.sort_by(f64::total_cmp);
    InputError::require(
        sorted.windows(2).all(|w| w[0] != w[1]),
        "lambdas",
        "no λ repeated",
        shown(),
    )
}

impl ObjectiveParts {
    /// Y = λ E_f + (1 − λ) E_p.
    pub fn y(&self, lambda: f64) -> f64 {
        lambda * self.e_f + (1.0 - lambda) * self.e_p
    }
}

/// Value at u = 0 of the least-squares quadratic through `pts` (u, y).
fn local_quadratic_at_zero(pts: &[(f64, f64)]) -> Option<f64> {
    let (mut s, mut t) = ([0.0f64; 5], [0.0f64; 3]);
    for &(u, y) in pts {
        let mut up = 1.0;
        for sk in &mut s {
            *sk += up;
            up *= u;
        }
        t[0] += y;
        t[1] += u * y;
        t[2] += u * u * y;
    }
    let m = nalgebra::Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    m.lu().solve(&nalgebra::Vector3::new(t[0], t[1], t[2])).map(|c| c[0])
}

/// σ: the scatter of one load sample of a record (module doc): 1.4826·median|dev|/√1.5,
/// dev = y_i minus the line through its two neighbours (robust to the curve's shape and to
/// a few outliers; white noise σ gives dev a variance of 1.5 σ² on even spacing). NaN for
/// fewer than 3 points.
pub fn record_noise(points: &[(f64, f64)]) -> f64 {
    let mut dev: Vec<f64> = points
        .windows(3)
        .map(|w| {
            let t = (w[1].0 - w[0].0) / (w[2].0 - w[0].0);
            (w[1].1 - (w[0].1 + t * (w[2].1 - w[0].1))).abs()
        })
        .collect();
    if dev.is_empty() {
        return f64::NAN;
    }
    dev.sort_by(f64::total_cmp);
    1.4826 * dev[dev.len() / 2] / 1.5f64.sqrt()
}

/// Half width of the smoothing window of P_exp and P_num, a fraction of the opening range.
const SMOOTHING_HALF_WIDTH: f64 = 0.03;

/// Fewest samples in a smoothing window (a record too sparse for ±3 % of its range takes
/// the samples nearest each one).
const MIN_SMOOTHING_SAMPLES: usize = 25;

/// The largest value of `points` (opening, load) smoothed by local quadratic regression over
/// ±3 % of the opening range around each point (at least 25 points; module doc); −∞ when no
/// window can be fitted. P_exp of a noisy record, and the smooth peak of a computed curve
/// whose sensitivity the Gauss–Newton refinement uses (module doc of `refine`).
pub(super) fn smoothed_peak(points: &[(f64, f64)]) -> f64 {
    smoothed_peak_window(points).map_or(f64::NEG_INFINITY, |(_, v)| v)
}

/// The sample whose smoothing window gives [`smoothed_peak`], and that value.
fn smoothed_peak_window(points: &[(f64, f64)]) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for k in 0..points.len() {
        if let Some(v) = smoothed_at(points, k, |i| points[i].1) {
            if best.is_none_or(|b| v > b.1) {
                best = Some((k, v));
            }
        }
    }
    best
}

/// The local quadratic regression of `value(point)` over the smoothing window of sample `k`
/// of `points` ([`smoothed_peak`]), at its opening: linear in the values, so that with the
/// values' rates it gives the rate of the smoothed value.
fn smoothed_at(points: &[(f64, f64)], k: usize, value: impl Fn(usize) -> f64) -> Option<f64> {
    let half = SMOOTHING_HALF_WIDTH * (points[points.len() - 1].0 - points[0].0);
    let d = points[k].0;
    // the openings increase: the window is an index range
    let (mut lo, mut hi) = (
        points.partition_point(|p| p.0 < d - half),
        points.partition_point(|p| p.0 <= d + half),
    );
    if hi - lo < MIN_SMOOTHING_SAMPLES {
        let side = MIN_SMOOTHING_SAMPLES / 2;
        (lo, hi) = (k.saturating_sub(side), (k + side + 1).min(points.len()));
    }
    let window: Vec<(f64, f64)> = (lo..hi).map(|i| (points[i].0 - d, value(i))).collect();
    local_quadratic_at_zero(&window)
}

impl TargetCurve {
    /// Validates `points`: at least 10, finite, openings ≥ 0 and strictly increasing, some
    /// positive load.
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, InputError> {
        InputError::require(points.len() >= 10, "experiment", "at least 10 records", points.len())?;
        for (k, &(d, f)) in points.iter().enumerate() {
            InputError::require(
                d.is_finite() && f.is_finite(),
                "experiment",
                "finite openings and loads",
                format!("record {}", k + 1),
            )?;
            InputError::require(
                d >= 0.0,
                "experiment displacement_mm",
                "≥ 0",
                format!("{d} at record {}", k + 1),
            )?;
            if k > 0 {
                InputError::require(
                    d > points[k - 1].0,
                    "experiment displacement_mm",
                    "strictly increasing",
                    format!("{d} at record {}", k + 1),
                )?;
            }
        }
        let raw = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        InputError::require(raw > 0.0, "experiment load_N", "some positive load", raw)?;
        let sigma = record_noise(&points);
        if sigma < 1e-3 * raw {
            return Ok(Self {
                points,
                peak_n: raw,
                raw_peak_n: raw,
                smoothed: false,
            });
        }
        let smooth = smoothed_peak(&points);
        Ok(Self {
            points,
            peak_n: if smooth.is_finite() { smooth } else { raw },
            raw_peak_n: raw,
            smoothed: smooth.is_finite(),
        })
    }

    /// Opening range \[mm\].
    pub fn range(&self) -> [f64; 2] {
        [self.points[0].0, self.points[self.points.len() - 1].0]
    }

    /// E_f and E_p of `curve` at `n` openings. The curve must cover the experiment's range.
    pub fn compare(&self, curve: &Curve, n: usize) -> Result<ObjectiveParts, InputError> {
        let num: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.opening_mm, p.load_n)).collect();
        self.compare_points(&num, n)
    }

    /// E_f and E_p of computed (displacement, load) pairs `num` in the experiment's abscissa
    /// (the opening, or δ₁ for mode II) at `n` points. Where `num` goes back and forth (a
    /// snap-back traced by path following) the load at a displacement is that of the first
    /// branch reaching it, what displacement control of the actuator would record. The
    /// computed points must reach the experiment's last displacement.
    pub fn compare_points(&self, num: &[(f64, f64)], n: usize) -> Result<ObjectiveParts, InputError> {
        let r = self.residuals(num, n)?;
        Ok(ObjectiveParts {
            e_f: r.fit.iter().map(|x| x * x).sum::<f64>().sqrt(),
            e_p: r.peak.abs(),
            p_num: r.p_num,
        })
    }

    /// The residuals behind Eq. 5.2 of computed (displacement, load) pairs `num` at `n`
    /// openings (as [`Self::compare_points`], which is their norm): the scaled load
    /// residuals whose norm is E_f, the signed peak residual whose magnitude is E_p, the
    /// smooth peak residual, and the load residuals at the record's own samples.
    ///
    /// # Errors
    /// As [`Self::compare_points`].
    pub fn residuals(&self, num: &[(f64, f64)], n: usize) -> Result<Residuals, InputError> {
        InputError::require(n >= 2, "n_points", "≥ 2", n)?;
        let hi = self.range()[1];
        let end = num.iter().map(|p| p.0).fold(0.0, f64::max);
        InputError::require(
            end >= hi * (1.0 - 1e-9),
            "forward run",
            "a curve covering the experiment's range",
            format!("ends at {end} mm < {hi} mm"),
        )?;
        let mut fit = Vec::with_capacity(n);
        let mut f2 = 0.0;
        for d in self.openings(n) {
            // a run may end within 1e-9 of the last opening
            let fe = load_on_first_branch(&self.points, d).unwrap_or(0.0);
            fit.push(fe - load_on_first_branch(num, d.min(end)).unwrap_or(0.0));
            f2 += fe * fe;
        }
        let norm = f2.sqrt();
        for r in &mut fit {
            *r /= norm;
        }
        // computed curve sampled like the record: the computed loads at the record's openings
        let sampled: Vec<(f64, f64)> = self
            .points
            .iter()
            .map(|p| (p.0, load_on_first_branch(num, p.0).unwrap_or(0.0)))
            .collect();
        let smooth_num = smoothed_peak(&sampled);
        let p_num = if self.smoothed && smooth_num.is_finite() {
            smooth_num
        } else {
            sampled.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)
        };
        Ok(Residuals {
            fit,
            peak: (self.peak_n - p_num) / self.peak_n,
            smooth_peak: (self.peak_n - smooth_num) / self.peak_n,
            p_num,
            samples: self.points.iter().zip(&sampled).map(|(e, c)| e.1 - c.1).collect(),
        })
    }

    /// The n equally spaced openings of Eq. 5.2 over the record's range, the last clamped to
    /// it (lo + (hi − lo)·1 can round past hi).
    fn openings(&self, n: usize) -> impl Iterator<Item = f64> {
        let [lo, hi] = self.range();
        (0..n).map(move |i| (lo + (hi - lo) * i as f64 / (n - 1) as f64).min(hi))
    }

    /// The rates of [`Self::residuals`] along one parameter, from the rates (δ̇, Ṗ) of the
    /// computed points `num` ([`crate::solver::CurveSensitivity`]): the same openings, the
    /// same interpolation (`interp_rate`), the smoothed peak's rate from the window that
    /// gives its value.
    pub fn residual_rates(&self, num: &[(f64, f64)], rates: &[(f64, f64)], n: usize) -> ResidualRates {
        let end = num.iter().map(|p| p.0).fold(0.0, f64::max);
        let mut f2 = 0.0;
        let mut fit = Vec::with_capacity(n);
        for d in self.openings(n) {
            let fe = load_on_first_branch(&self.points, d).unwrap_or(0.0);
            f2 += fe * fe;
            fit.push(-load_rate_on_first_branch(num, rates, d.min(end)));
        }
        let norm = f2.sqrt();
        fit.iter_mut().for_each(|r| *r /= norm);
        let samples: Vec<f64> = self
            .points
            .iter()
            .map(|p| -load_rate_on_first_branch(num, rates, p.0))
            .collect();
        let sampled: Vec<(f64, f64)> = self
            .points
            .iter()
            .map(|p| (p.0, load_on_first_branch(num, p.0).unwrap_or(0.0)))
            .collect();
        let smooth_peak = smoothed_peak_window(&sampled)
            .and_then(|(k, _)| smoothed_at(&sampled, k, |i| -samples[i]))
            .map_or(0.0, |rate| -rate / self.peak_n);
        ResidualRates {
            fit,
            smooth_peak,
            samples,
        }
    }
}

/// The rates of the residuals of [`Residuals`] along one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualRates {
    /// Of `fit`.
    pub fit: Vec<f64>,
    /// Of `smooth_peak`.
    pub smooth_peak: f64,
    /// Of `samples` [N per unit].
    pub samples: Vec<f64>,
}

/// The residuals of one computed curve against a record ([`TargetCurve::residuals`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Residuals {
    /// (f_exp − f_num)/‖f_exp‖ at the n openings of Eq. 5.2: ‖fit‖ = E_f.
    pub fit: Vec<f64>,
    /// (P_exp − P_num)/P_exp with P_num the computed peak at the record's openings, smoothed
    /// as P_exp is (module doc): |peak| = E_p.
    pub peak: f64,
    /// (P_exp − P̃_num)/P_exp with P̃_num the smoothed peak of the computed loads at the
    /// record's openings (the smoother of P_exp): a smooth function of the parameters whose
    /// derivative stands for that of `peak`, a maximum over samples.
    pub smooth_peak: f64,
    /// P_num \[N\] (of `peak`).
    pub p_num: f64,
    /// f_exp,i − f_num(δ_i) at the record's samples \[N\] (the likelihood of the uncertainty).
    pub samples: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::CurvePoint;

    #[test]
    fn lambda_outside_zero_one_is_refused_by_name() {
        for bad in [-0.1, 1.5, f64::NAN] {
            let e = check_lambda(bad).unwrap_err().to_string();
            assert!(e.contains("lambda") && e.contains("0 ≤ λ ≤ 1"), "{e}");
        }
        assert!(check_lambda(0.0).is_ok() && check_lambda(1.0).is_ok());
    }

    #[test]
    fn a_sweeps_lambdas_are_refused_empty_out_of_range_or_repeated() {
        for (bad, requirement) in [
            (vec![], "at least one λ"),
            (vec![0.0, 1.2], "0 ≤ λ ≤ 1"),
            (vec![0.5, 0.0, 0.5], "no λ repeated"),
            (vec![-0.0, 0.0], "no λ repeated"),
        ] {
            let e = check_lambdas(&bad).unwrap_err().to_string();
            assert!(e.contains(requirement), "{bad:?}: {e}");
        }
        assert!(check_lambdas(&[0.0, 0.5, 1.0]).is_ok());
    }

    fn curve(pts: &[(f64, f64)]) -> Curve {
        let mut c = Curve::default();
        for &(d, f) in pts {
            c.points.push(CurvePoint {
                opening_mm: d,
                load_n: f,
                ..CurvePoint::unloaded(0.0)
            });
        }
        c
    }

    #[test]
    fn bad_records_are_refused() {
        let ok: Vec<(f64, f64)> = (0..20).map(|i| (i as f64 * 0.1, 1.0)).collect();
        assert!(TargetCurve::new(ok.clone()).is_ok());
        let mut bad = ok.clone();
        bad[5].0 = bad[4].0;
        assert!(TargetCurve::new(bad)
            .unwrap_err()
            .to_string()
            .contains("strictly increasing"));
        let mut bad = ok.clone();
        bad[3].1 = f64::NAN;
        assert!(TargetCurve::new(bad).is_err());
        let mut bad = ok.clone();
        bad[0].0 = -0.1;
        assert!(TargetCurve::new(bad).is_err());
        assert!(TargetCurve::new(ok[..5].to_vec()).is_err());
    }

    #[test]
    fn eq_5_2_on_hand_computed_curves() {
        // exp: f = 1 + d on [0, 1]; num: f = 1.1 (1 + d)  ⇒ E_f = 0.1 exactly, E_p = 0.1
        let exp: Vec<(f64, f64)> = (0..=10).map(|i| (0.1 * i as f64, 1.0 + 0.1 * i as f64)).collect();
        let e = TargetCurve::new(exp).unwrap();
        assert!((e.raw_peak_n - 2.0).abs() < 1e-12);
        let num: Vec<(f64, f64)> = (0..=20)
            .map(|i| (0.05 * i as f64, 1.1 * (1.0 + 0.05 * i as f64)))
            .collect();
        let parts = e.compare(&curve(&num), 11).unwrap();
        assert!((parts.e_f - 0.1).abs() < 1e-12, "{parts:?}");
        assert!((parts.y(0.5) - 0.5 * (parts.e_f + parts.e_p)).abs() < 1e-15);
        // a run that stops early is an error, never a short comparison
        assert!(e.compare(&curve(&num[..10]), 11).is_err());
    }

    #[test]
    fn smoothed_peak_removes_the_upward_bias_of_noise() {
        // A parabola-topped curve with ±1.5 % alternating scatter: the raw maximum is biased
        // up by the scatter, the parabola through the peak window is not.
        let pts: Vec<(f64, f64)> = (0..200)
            .map(|i| {
                let d = 0.01 * i as f64;
                let f = 100.0 - 50.0 * (d - 1.0).powi(2);
                (d, f * (1.0 + if i % 2 == 0 { 0.015 } else { -0.015 }))
            })
            .collect();
        let e = TargetCurve::new(pts).unwrap();
        assert!(e.raw_peak_n > 101.0);
        // the window holds 25 samples (±3 % would hold 13): the scatter left after
        // smoothing is about 1.5 %/√25 = 0.3 %, far below the raw maximum's bias
        assert!((e.peak_n - 100.0).abs() < 0.4, "{}", e.peak_n);
    }

    #[test]
    fn a_sharp_early_peak_is_compared_like_for_like() {
        // A DCB-like curve over 20 mm with its corner peak (387.5 N) at 0.8 mm: linear rise,
        // then P ∝ δ^(−1/2) (beam theory at a growing crack); the record is the curve at
        // 1000 openings with ±1.5 % alternating scatter.
        let model = |d: f64| {
            if d <= 0.8 {
                387.5 * d / 0.8
            } else {
                387.5 * (0.8 / d).sqrt()
            }
        };
        let record: Vec<(f64, f64)> = (1..=1000)
            .map(|i| {
                let d = 0.02 * i as f64;
                (d, model(d) * (1.0 + if i % 2 == 0 { 0.015 } else { -0.015 }))
            })
            .collect();
        let e = TargetCurve::new(record).unwrap();
        // the ±0.6 mm window flattens the corner: the smoothed P_exp is several % low ...
        assert!(e.smoothed && e.peak_n < 0.97 * 387.5, "{}", e.peak_n);
        // ... and so is the same smoother's peak of the model itself, so that the model the
        // record was made from has E_p at the level of the scatter left after smoothing
        // (1.5 %/√61 ≈ 0.2 %), not the smoother's bias
        let num: Vec<(f64, f64)> = (0..=4000)
            .map(|i| (0.005 * i as f64, model(0.005 * i as f64)))
            .collect();
        let parts = e.compare_points(&num, 100).unwrap();
        assert!(parts.e_p < 2e-3, "{parts:?}");
        assert!((parts.p_num - e.peak_n).abs() < 2e-3 * e.peak_n, "{parts:?}");
    }
}
