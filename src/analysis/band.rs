//! The prediction band of a simulated curve: the load at the openings of a regular grid over
//! the curve with a 95 % interval, propagated linearly from the covariance of the law's fitted
//! parameters, optionally from the uncertainty of the arm modulus, and optionally from the
//! scatter between replicate specimens of the series (each run with its own fitted law and
//! arm modulus).
//!
//! ```text
//! C        covariance of ln θ of the fitted parameters (fit.json: uncertainty_basis.covariance_log)
//! g_j(δ)   θ_j ∂P(δ)/∂θ_j at the fixed opening δ: the rate of the linear interpolant through
//!          the curve's points, which move with θ under path following (`solver`'s
//!          load_rate_on_first_branch, the fit's own residual rates)
//! m(δ)     ½ (P₊(δ) − P₋(δ))                  the load's change for one standard deviation of the
//!          arm modulus (runs at E (1 ± σ_E), all moduli scaled together)
//! V(δ)     gᵀ C g + m²                         (the modulus independent of the law)
//! s²(δ)    sample variance of the loads P_i(δ) of n replicate runs (n − 1 degrees of freedom)
//! var(δ)   V + (1 + 1/n) s²                    (a new specimen about the series' law, which
//!                                               stands for the replicates' mean: ȳ ± t s √(1 + 1/n))
//! ν(δ)     var² / (((1 + 1/n) s²)² / (n − 1))  (Welch–Satterthwaite; V taken as known, ν = ∞
//!                                               without replicates)
//! band     P(δ) ± t₀.₉₇₅(ν) √var(δ)            (linear in ln θ, Gaussian; 1.96 without replicates)
//! peak     g and m at the peak point's opening: the rate of a maximum is the rate at the fixed
//!          opening of the maximum (the envelope theorem, dP_max/dθ = ∂P/∂θ|δ*); m = ½ (max P₊ − max P₋);
//!          s² of the replicates' peak loads (unknown for one that stops short of the curve while
//!          its load rises)
//! ```
//! On a grid rather than at the curve's own points: a path-following curve has steps that
//! move the opening by round-off while the load drops, where the rate at a fixed opening is
//! that of the drop's position, large over a vanishing interval of openings.
//!
//! Without replicates the band is the law's and the modulus' uncertainty, not the scatter
//! between specimens in anything else (their a₀ datum, their R-curves): a held-out record
//! outside it differs from the fitted ones by more than those two explain. With replicates it
//! is a prediction interval for another specimen of the series, as wide as the replicates
//! scatter and as their number supports (t₀.₉₇₅ is 12.7 for two, 4.3 for three); their runs
//! share the config's a₀, so the scatter of the a₀ datum itself is not in it.
use serde::Serialize;

use super::student_t::t_95;
use crate::error::InputError;
use crate::solver::{load_on_first_branch, load_rate_on_first_branch, Curve};

/// The two-sided 95 % quantile of the normal distribution.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// One point of a band.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BandPoint {
    /// Opening δ \[mm\].
    pub opening_mm: f64,
    /// Load P \[N\].
    pub load_n: f64,
    /// Standard deviation of the load at this opening \[N\].
    pub sd_n: f64,
    /// The 95 % coverage factor: the band is load ± factor × sd (1.96, or Student's t at the
    /// Welch–Satterthwaite degrees of freedom with replicates).
    pub factor_95: f64,
}

/// The band of a curve (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct PredictionBand {
    /// The grid's openings with the load and its standard deviation.
    pub points: Vec<BandPoint>,
    /// Peak load \[N\] and its standard deviation.
    pub peak_n: f64,
    /// Standard deviation of the peak load \[N\].
    pub peak_sd_n: f64,
    /// The peak's 95 % coverage factor.
    pub peak_factor_95: f64,
}

/// What the band's variance holds.
#[derive(Clone, Copy, Debug)]
pub struct BandSources<'a> {
    /// The covariance of ln θ of the parameters whose sensitivities the curve carries, in
    /// their order (None: the law is taken as known).
    pub covariance_log: Option<&'a [Vec<f64>]>,
    /// The parameters θ_j (their values; the rates are per unit of θ_j).
    pub theta: &'a [f64],
    /// The runs at E (1 + σ_E) and E (1 − σ_E) (None: the modulus is taken as known).
    pub modulus: Option<(&'a Curve, &'a Curve)>,
    /// The runs of two or more replicate specimens (None: no scatter between specimens).
    pub replicates: Option<&'a [Curve]>,
}

/// The standard deviation and the 95 % coverage factor of a prediction whose known variance
/// is `known` and whose replicates give the loads `replicate_loads` (module doc: var, ν).
fn sd_and_factor(known: f64, replicate_loads: &[f64]) -> (f64, f64) {
    let n = replicate_loads.len();
    if n < 2 {
        return (known.sqrt(), Z_95);
    }
    let mean = replicate_loads.iter().sum::<f64>() / n as f64;
    let s2 = replicate_loads.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let scatter = (1.0 + 1.0 / n as f64) * s2;
    let var = known + scatter;
    let nu = if scatter > 0.0 {
        var * var / (scatter * scatter / (n - 1) as f64)
    } else {
        f64::INFINITY
    };
    (var.sqrt(), t_95(nu))
}

/// Openings of a band's grid.
pub const BAND_OPENINGS: usize = 400;

/// The band of `curve` (module doc) at `n` openings equally spaced over its range.
///
/// # Errors
/// [`InputError::Requirement`] when the covariance is not k × k for the curve's k
/// sensitivities (or the curve has none while a covariance is given), or has a negative
/// variance, when neither source is given, or the curve has fewer than two points or `n < 2`.
pub fn prediction_band(curve: &Curve, sources: &BandSources, n: usize) -> Result<PredictionBand, InputError> {
    InputError::require(
        sources.covariance_log.is_some() || sources.modulus.is_some() || sources.replicates.is_some(),
        "band",
        "a covariance of the law's parameters, a modulus uncertainty or replicates (or several)",
        "none",
    )?;
    let replicates = sources.replicates.unwrap_or_default();
    InputError::require(
        sources.replicates.is_none() || replicates.len() >= 2,
        "band replicates",
        "two runs or more (a sample variance)",
        replicates.len(),
    )?;
    let num: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.opening_mm, p.load_n)).collect();
    InputError::require(
        num.len() >= 2 && n >= 2,
        "band",
        "a curve of two points or more, and two openings",
        num.len(),
    )?;
    // per parameter j, the rates (δ̇, Ṗ) of the points
    let law = match sources.covariance_log {
        Some(c) => {
            let s = curve.sensitivity.as_ref();
            let k = s.map_or(0, |s| s.parameters.len());
            InputError::require(
                k > 0 && c.len() == k && c.iter().all(|row| row.len() == k) && sources.theta.len() == k,
                "band covariance",
                "a k × k covariance for the k parameters whose sensitivities the run carries",
                format!("{} rows for {k} parameters", c.len()),
            )?;
            InputError::require(
                (0..k).all(|j| c[j][j] >= 0.0 && c[j][j].is_finite()),
                "band covariance",
                "finite, non-negative variances",
                format!("{:?}", (0..k).map(|j| c[j][j]).collect::<Vec<_>>()),
            )?;
            let s = s.expect("k > 0");
            let rates: Vec<Vec<(f64, f64)>> = (0..k).map(|j| (0..num.len()).map(|i| s.rate(i, j)).collect()).collect();
            Some((c, rates))
        }
        None => None,
    };
    let law_variance = |d: f64| -> f64 {
        let Some((c, rates)) = &law else {
            return 0.0;
        };
        let g: Vec<f64> = (rates.iter().zip(sources.theta))
            .map(|(r, theta)| theta * load_rate_on_first_branch(&num, r, d))
            .collect();
        let k = g.len();
        (0..k)
            .map(|a| (0..k).map(|b| g[a] * c[a][b] * g[b]).sum::<f64>())
            .sum::<f64>()
            .max(0.0)
    };
    let modulus_change = |d: f64| -> f64 {
        sources
            .modulus
            .map_or(0.0, |(up, down)| match (up.load_at(d), down.load_at(d)) {
                (Some(u), Some(l)) => 0.5 * (u - l),
                // an opening one of the runs does not reach: its change is unknown
                _ => f64::NAN,
            })
    };
    // the replicates' loads at d; an opening one of them does not reach has no scatter known
    let replicate_loads =
        |d: f64| -> Vec<f64> { replicates.iter().map(|c| c.load_at(d).unwrap_or(f64::NAN)).collect() };
    let (lo, hi) = (num[0].0, num.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max));
    let points = (0..n)
        .filter_map(|i| {
            let d = (lo + (hi - lo) * i as f64 / (n - 1) as f64).min(hi);
            let load = load_on_first_branch(&num, d)?;
            let (sd, factor) = sd_and_factor(law_variance(d) + modulus_change(d).powi(2), &replicate_loads(d));
            Some(BandPoint {
                opening_mm: d,
                load_n: load,
                sd_n: sd,
                factor_95: factor,
            })
        })
        .collect();
    let peak = curve.peak().ok_or_else(|| InputError::Requirement {
        field: "band",
        requirement: "a curve with a peak",
        value: "none".into(),
    })?;
    let peak_of = |c: &Curve| c.points.iter().map(|p| p.load_n).fold(f64::NEG_INFINITY, f64::max);
    let peak_modulus = sources
        .modulus
        .map_or(0.0, |(up, down)| 0.5 * (peak_of(up) - peak_of(down)));
    // a replicate that ends short of the curve while its load still rises has no known peak
    let end = |c: &Curve| c.points.last().map_or(f64::NAN, |p| p.opening_mm);
    let replicate_peaks: Vec<f64> = (replicates.iter())
        .map(|r| {
            let (peak, last) = (peak_of(r), r.points.last().map_or(f64::NAN, |p| p.load_n));
            if peak == last && end(r) < end(curve) {
                f64::NAN
            } else {
                peak
            }
        })
        .collect();
    let (peak_sd, peak_factor) = sd_and_factor(law_variance(peak.opening_mm) + peak_modulus.powi(2), &replicate_peaks);
    Ok(PredictionBand {
        points,
        peak_n: peak.load_n,
        peak_sd_n: peak_sd,
        peak_factor_95: peak_factor,
    })
}

impl PredictionBand {
    /// The 95 % interval of the peak load \[N\].
    pub fn peak_95_n(&self) -> [f64; 2] {
        let half = self.peak_factor_95 * self.peak_sd_n;
        [self.peak_n - half, self.peak_n + half]
    }

    /// The band's lower and upper 95 % edges, (opening, load) each.
    pub fn edges(&self) -> [Vec<(f64, f64)>; 2] {
        [-1.0, 1.0].map(|side| {
            (self.points.iter())
                .filter(|p| p.sd_n.is_finite())
                .map(|p| (p.opening_mm, p.load_n + side * p.factor_95 * p.sd_n))
                .collect()
        })
    }

    /// The fraction of `reference`'s samples inside the 95 % band, over the openings the band
    /// covers (each edge interpolated linearly in the opening, at the first segment that
    /// contains it), and how many samples that is; None when none is covered.
    pub fn inside_fraction(&self, reference: &[(f64, f64)]) -> Option<(f64, usize)> {
        let [lo, hi] = self.edges();
        let (mut inside, mut covered) = (0, 0);
        for &(d, p) in reference {
            if let (Some(l), Some(h)) = (load_on_first_branch(&lo, d), load_on_first_branch(&hi, d)) {
                covered += 1;
                inside += usize::from(l <= p && p <= h);
            }
        }
        (covered > 0).then(|| (inside as f64 / covered as f64, covered))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{CurvePoint, CurveSensitivity};

    /// P = θ₀ δ (1 − δ/θ₁) on δ = 0…1 under opening control (∂δ/∂θ = 0), with its exact rates.
    fn parabola(theta: [f64; 2]) -> Curve {
        let n = 101;
        let mut opening = Vec::new();
        let mut load = Vec::new();
        let points = (0..n)
            .map(|i| {
                let d = i as f64 / (n - 1) as f64;
                opening.extend([0.0, 0.0]);
                load.extend([d * (1.0 - d / theta[1]), theta[0] * d * d / theta[1].powi(2)]);
                CurvePoint {
                    opening_mm: d,
                    load_n: theta[0] * d * (1.0 - d / theta[1]),
                    ..CurvePoint::unloaded(0.0)
                }
            })
            .collect();
        Curve {
            points,
            sensitivity: Some(CurveSensitivity {
                parameters: vec![0, 1],
                opening,
                load,
            }),
            ..Curve::default()
        }
    }

    /// The law's part of the variance is gᵀ C g with g = θ ∂P/∂θ: for C = diag(a², b²) and
    /// P = θ₀ δ (1 − δ/θ₁), var = (a P)² + (b θ₀ δ²/θ₁)²; a correlation adds 2ρab of the
    /// cross term. The modulus part is half the difference of the two runs, and both add.
    #[test]
    fn the_variance_is_the_quadratic_form_of_the_rates_plus_the_modulus_part() {
        let theta = [100.0, 2.0];
        let curve = parabola(theta);
        let (a, b, rho) = (0.05, 0.1, -0.5);
        let c = vec![vec![a * a, rho * a * b], vec![rho * a * b, b * b]];
        let sources = BandSources {
            covariance_log: Some(&c),
            theta: &theta,
            modulus: None,
            replicates: None,
        };
        let band = prediction_band(&curve, &sources, 101).unwrap();
        for p in &band.points {
            let d = p.opening_mm;
            let (g0, g1) = (p.load_n, theta[0] * d * d / theta[1]);
            let exact = ((a * g0).powi(2) + (b * g1).powi(2) + 2.0 * rho * a * b * g0 * g1).sqrt();
            assert!(
                (p.sd_n - exact).abs() < 1e-10 * theta[0],
                "δ {d}: {} against {exact}",
                p.sd_n
            );
        }
        // the peak of P is at δ = θ₁/2 = 1 (the last point): P = 50, g = (50, 50)
        let peak_sd = ((a * 50.0).powi(2) + (b * 50.0).powi(2) + 2.0 * rho * a * b * 2500.0).sqrt();
        assert!((band.peak_sd_n - peak_sd).abs() < 1e-9, "{}", band.peak_sd_n);
        assert_eq!(
            band.peak_95_n(),
            [50.0 - Z_95 * band.peak_sd_n, 50.0 + Z_95 * band.peak_sd_n]
        );
        // a modulus that scales the load by 1 ± 0.02: m = 0.02 P, added in quadrature
        let scaled = |f: f64| parabola([theta[0] * f, theta[1]]);
        let (up, down) = (scaled(1.02), scaled(0.98));
        let both = prediction_band(
            &curve,
            &BandSources {
                modulus: Some((&up, &down)),
                ..sources
            },
            101,
        )
        .unwrap();
        for (p, q) in band.points.iter().zip(&both.points) {
            let expected = (p.sd_n.powi(2) + (0.02 * p.load_n).powi(2)).sqrt();
            assert!((q.sd_n - expected).abs() < 1e-9, "{} against {expected}", q.sd_n);
        }
        let modulus_only = prediction_band(
            &curve,
            &BandSources {
                covariance_log: None,
                theta: &[],
                modulus: Some((&up, &down)),
                replicates: None,
            },
            101,
        )
        .unwrap();
        assert!((modulus_only.peak_sd_n - 0.02 * 50.0).abs() < 1e-9);
    }

    /// A point that moves along the curve (∂δ/∂θ ≠ 0, as under path following) carries the
    /// load rate at its own opening; the band takes the rate at the fixed opening, ∂P − s ∂δ.
    /// Here P = δ (a line of slope 1) whose points all move by ∂δ/∂θ = 1, ∂P/∂θ = 1: the load
    /// at a fixed opening does not change, and the band is zero.
    #[test]
    fn a_point_moving_along_the_curve_has_no_variance_at_its_opening() {
        let n = 11;
        let curve = Curve {
            points: (0..n)
                .map(|i| CurvePoint {
                    opening_mm: i as f64,
                    load_n: i as f64,
                    ..CurvePoint::unloaded(0.0)
                })
                .collect(),
            sensitivity: Some(CurveSensitivity {
                parameters: vec![0],
                opening: vec![1.0; n],
                load: vec![1.0; n],
            }),
            ..Curve::default()
        };
        let c = vec![vec![0.01]];
        let band = prediction_band(
            &curve,
            &BandSources {
                covariance_log: Some(&c),
                theta: &[1.0],
                modulus: None,
                replicates: None,
            },
            11,
        )
        .unwrap();
        assert!(band.points.iter().all(|p| p.sd_n.abs() < 1e-12), "{:?}", band.points);
        // the peak, the last point, too: the load at its opening does not change
        assert!(band.peak_sd_n.abs() < 1e-12);
    }

    /// Replicates whose loads are 0.9, 1.0 and 1.1 times the curve's: s = 0.1 P at every
    /// opening, var = (1 + 1/3) s² and ν = n − 1 = 2 without a known part, so the band is
    /// P ± 4.303 · 0.1 P · √(4/3) (t₀.₉₇₅(2) in closed form), the peak's too. With the law's
    /// part V = (a P)² added, the degrees of freedom are Welch–Satterthwaite's,
    /// ν = 2 (V + (4/3) s²)² / ((4/3) s²)².
    #[test]
    fn replicates_widen_the_band_by_students_t_at_their_degrees_of_freedom() {
        let theta = [100.0, 2.0];
        let curve = parabola(theta);
        let replicates: Vec<Curve> = [0.9, 1.0, 1.1].map(|f| parabola([theta[0] * f, theta[1]])).into();
        let only = BandSources {
            covariance_log: None,
            theta: &[],
            modulus: None,
            replicates: Some(&replicates),
        };
        let band = prediction_band(&curve, &only, 101).unwrap();
        let t2 = 0.95 * (2.0 / (1.0 - 0.95f64 * 0.95)).sqrt();
        for p in &band.points {
            let sd = 0.1 * p.load_n * (4.0f64 / 3.0).sqrt();
            assert!((p.sd_n - sd).abs() < 1e-9 * theta[0], "{} against {sd}", p.sd_n);
            if p.load_n > 0.0 {
                assert!((p.factor_95 - t2).abs() < 1e-9, "{}", p.factor_95);
            }
        }
        let half = t2 * 0.1 * 50.0 * (4.0f64 / 3.0).sqrt();
        let [lo, hi] = band.peak_95_n();
        assert!(
            (lo - (50.0 - half)).abs() < 1e-8 && (hi - (50.0 + half)).abs() < 1e-8,
            "{lo}, {hi}"
        );
        // the law's part, 3 % of the load, with the replicates' scatter
        let a = 0.03;
        let c = vec![vec![a * a, 0.0], vec![0.0, 0.0]];
        let both = prediction_band(
            &curve,
            &BandSources {
                covariance_log: Some(&c),
                theta: &theta,
                ..only
            },
            101,
        )
        .unwrap();
        let (known, scatter) = (a * a, 0.01 * 4.0 / 3.0);
        let nu = 2.0 * (known + scatter).powi(2) / scatter.powi(2);
        let p = both.points[50];
        assert!((p.sd_n - p.load_n * (known + scatter).sqrt()).abs() < 1e-9);
        assert!(
            (p.factor_95 - t_95(nu)).abs() < 1e-12 && p.factor_95 < t2,
            "{} at ν {nu}",
            p.factor_95
        );
        // one replicate has no variance: refused
        let e = prediction_band(
            &curve,
            &BandSources {
                replicates: Some(&replicates[..1]),
                ..only
            },
            101,
        )
        .unwrap_err();
        assert!(e.to_string().contains("two runs or more"), "{e}");
        // replicates that agree add nothing, and the factor is the normal one
        let same: Vec<Curve> = vec![curve.clone(), curve.clone()];
        let none = prediction_band(
            &curve,
            &BandSources {
                replicates: Some(&same),
                ..only
            },
            101,
        )
        .unwrap();
        assert!(none.points.iter().all(|p| p.sd_n == 0.0 && p.factor_95 == Z_95));
        // a replicate that stops at δ = 0.5 (its load still rising): the band ends there, the
        // peak's interval is unknown
        let mut short = replicates.clone();
        short[2].points.truncate(51);
        let cut = prediction_band(
            &curve,
            &BandSources {
                replicates: Some(&short),
                ..only
            },
            101,
        )
        .unwrap();
        let [lo, _] = cut.edges();
        assert_eq!(lo.last().map(|p| p.0), Some(0.5));
        assert!(cut.peak_sd_n.is_nan(), "{}", cut.peak_sd_n);
    }

    /// The fraction of a reference inside the band, over the openings it covers.
    #[test]
    fn the_inside_fraction_counts_the_covered_samples() {
        let theta = [100.0, 2.0];
        let curve = parabola(theta);
        let c = vec![vec![0.01f64.powi(2), 0.0], vec![0.0, 0.0]];
        let band = prediction_band(
            &curve,
            &BandSources {
                covariance_log: Some(&c),
                theta: &theta,
                modulus: None,
                replicates: None,
            },
            101,
        )
        .unwrap();
        // the curve itself, then 3 % above it (outside ±1.96 %), and samples beyond δ = 1
        let on: Vec<(f64, f64)> = (1..=10)
            .map(|i| (0.1 * i as f64, 100.0 * 0.1 * i as f64 * (1.0 - 0.05 * i as f64)))
            .collect();
        assert_eq!(band.inside_fraction(&on), Some((1.0, 10)));
        let above: Vec<(f64, f64)> = on.iter().map(|&(d, p)| (d, 1.03 * p)).collect();
        assert_eq!(band.inside_fraction(&above), Some((0.0, 10)));
        let mixed: Vec<(f64, f64)> = on[..5].iter().chain(&above[5..]).copied().chain([(1.5, 0.0)]).collect();
        assert_eq!(band.inside_fraction(&mixed), Some((0.5, 10)));
        assert_eq!(band.inside_fraction(&[(2.0, 1.0)]), None);
    }

    #[test]
    fn a_band_without_a_source_or_with_a_wrong_covariance_is_refused() {
        let curve = parabola([100.0, 2.0]);
        let none = BandSources {
            covariance_log: None,
            theta: &[],
            modulus: None,
            replicates: None,
        };
        assert!(prediction_band(&curve, &none, 101)
            .unwrap_err()
            .to_string()
            .contains("none"));
        let small = vec![vec![0.01]];
        let e = prediction_band(
            &curve,
            &BandSources {
                covariance_log: Some(&small),
                theta: &[100.0],
                ..none
            },
            101,
        )
        .unwrap_err();
        assert!(e.to_string().contains("1 rows for 2 parameters"), "{e}");
        let negative = vec![vec![-0.01, 0.0], vec![0.0, 0.01]];
        let e = prediction_band(
            &curve,
            &BandSources {
                covariance_log: Some(&negative),
                theta: &[100.0, 2.0],
                ..none
            },
            101,
        )
        .unwrap_err();
        assert!(e.to_string().contains("non-negative"), "{e}");
    }
}
