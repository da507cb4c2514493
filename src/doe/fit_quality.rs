//! Does the fitted model describe the record? The final fit's load residual against the
//! record's own noise, and the likely reasons when it does not.
//!
//! ```text
//! σ        = record_noise: 1.4826·median|dev|/√1.5, dev = f_i − the line through its
//!            neighbours (the scatter of one sample, as for the objective's P_exp)
//! r        = √( mean_i (f_exp,i − f_num(δ_i))² )     RMS load residual at the record's samples
//!            (E_f of Eq. 5.2 is the same residual at n even openings over the RMS load:
//!             E_f ≈ r / rms(f_exp), so r = E_f·rms(f_exp) is what λ E_f of Y measures)
//! floor    = max(σ, 0.01·P_exp)                       the noise, or the forward model's accuracy
//! poor     ⇔ r > 3·floor
//! reasons  R-curve:  after the peak, CBT gives G = P²(a+Δ)²/(B E′ I) with C = δ/P =
//!                    2(a+Δ)³/(3E′I), so G ∝ (P²δ)^{2/3} whatever E′ and Δ; the record's G
//!                    rises when the median of (P²δ)^{2/3} over the last third of the rows
//!                    after the peak exceeds its value at the peak by more than 10 %
//!          modulus:  the initial compliances (the toe window, 10–50 % of the record's
//!                    peak, or the record's `initial_window` when its cleaning found one)
//!                    of the fitted curve and of the record differ by more than 10 %
//!          law:      otherwise (the bilinear law's shape, plasticity, a thick bond line)
//! ```
//! A model that describes the record leaves r ≈ σ (the residual is the noise); r = 3σ
//! means a systematic misfit of √8 ≈ 2.8 σ RMS, which no choice of parameters within the
//! model removed. The floor 1 % of the peak keeps a noise-free record (a simulated one)
//! from asking more than a forward model's discretization gives: the converged SSPH model
//! is within about 1 % of its references (docs/verification.md).
//!
//! The rise of G from the peak to the plateau: on records of a law with one G_c it is
//! −1.6 to +5.2 % (the shipped `paper_mode1_a50_reference`, `mode1`, `pirondi_reference`:
//! the zone is not quite formed at the peak of a long process zone, Pirondi's), on the
//! three measured `hartlen_dcb` records, whose author reports G rising from 0.3–0.5 to
//! 0.9–1.0 N/mm by fibre bridging, +11, +23 and +21 % (DCB-09, -06, -01; most of their
//! R-curve lies before the peak, where the load still rises): 10 % lies between. The 10 %
//! compliance margin is beyond what K₀, which the fit adjusts, changes in the initial slope.
use serde::Serialize;

use super::objective::{record_noise, TargetCurve};
use crate::error::InputError;
use crate::reduction::{initial_line, median};
use crate::solver::load_on_first_branch;

/// The initial compliances' default window, fractions of the record's peak (module doc).
const TOE_WINDOW: [f64; 2] = [0.10, 0.50];

/// The residual that makes a fit poor, in units of the floor.
const POOR_FACTOR: f64 = 3.0;
/// The model-accuracy part of the floor, as a fraction of P_exp.
const MODEL_ACCURACY: f64 = 0.01;
/// A rise of G from the peak to the plateau beyond this fraction is an R-curve.
const G_RISE: f64 = 0.10;
/// An initial-compliance difference beyond this fraction points at the modulus.
const COMPLIANCE_MARGIN: f64 = 0.10;

/// The fitted model against the record's noise (module doc): `fit_quality` in the JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitQuality {
    /// σ: the record's noise of one load sample \[N\].
    pub noise_n: f64,
    /// r: RMS load residual of the fit at the record's samples \[N\].
    pub rms_residual_n: f64,
    /// max(σ, 1 % of P_exp) \[N\].
    pub floor_n: f64,
    /// r / floor.
    pub ratio: f64,
    /// Relative rise of (P²δ)^{2/3} from the peak to the median of the last third of the
    /// rows after it, when the record has at least 6 rows after its peak.
    pub g_rise: Option<f64>,
    /// Initial compliance of the fitted curve over the record's, when both have a line.
    pub compliance_ratio: Option<f64>,
    /// The warning, when the fit is poor.
    pub warning: Option<String>,
}

/// G ∝ (P²δ)^{2/3} after the record's peak: the rise of the last third over the peak.
fn g_rise(record: &[(f64, f64)]) -> Option<f64> {
    let top = (0..record.len()).max_by(|&a, &b| record[a].1.total_cmp(&record[b].1))?;
    let after: Vec<f64> = record[top..]
        .iter()
        .map(|&(d, p)| (p * p * d).powf(2.0 / 3.0))
        .collect();
    if after.len() < 6 {
        return None;
    }
    let third = after.len() / 3;
    Some(median(&after[after.len() - third..]) / after[0] - 1.0)
}

/// Slope of the initial line of (δ, P) pairs over the load window `window` \[N\].
fn initial_slope(points: &[(f64, f64)], window: [f64; 2]) -> Option<f64> {
    let (d, p): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    initial_line(&p, &d, window).0.map(|f| f.slope)
}

/// What part of the crack growth a fit covers, and what its law can follow of an R-curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Propagation {
    /// The record before its peak only (the nearly linear part of a mode II fit).
    Absent,
    /// After the peak, with a law of one toughness G_c (bilinear).
    OneToughness,
    /// After the peak, with a bridging law (trilinear: G rising from G₁ to G₁ + G₂).
    Bridging,
}

/// The quality of a final fit (module doc): `record` the (δ, P) pairs fitted, `fitted` the
/// computed ones (covering the record's range), `propagation` what of the record after its
/// peak the fit includes and what its law follows, `initial_window` the record's initial
/// linear part (fractions of its peak) when its cleaning found one.
///
/// # Errors
/// [`InputError`] for a record that is not a target curve ([`TargetCurve::new`]).
pub fn fit_quality(
    record: &[(f64, f64)],
    fitted: &[(f64, f64)],
    propagation: Propagation,
    initial_window: Option<[f64; 2]>,
) -> Result<FitQuality, InputError> {
    let exp = TargetCurve::new(record.to_vec())?;
    let noise_n = record_noise(record);
    let residuals: Vec<f64> = (record.iter())
        .filter_map(|&(d, p)| load_on_first_branch(fitted, d).map(|f| (p - f).powi(2)))
        .collect();
    let rms_residual_n = (residuals.iter().sum::<f64>() / residuals.len().max(1) as f64).sqrt();
    let floor_n = noise_n.max(MODEL_ACCURACY * exp.peak_n);
    let ratio = rms_residual_n / floor_n;
    let g_rise = if propagation == Propagation::Absent {
        None
    } else {
        g_rise(record)
    };
    let window = initial_window.unwrap_or(TOE_WINDOW).map(|f| f * exp.raw_peak_n);
    let compliance_ratio = initial_slope(fitted, window)
        .zip(initial_slope(record, window))
        .map(|(f, r)| f / r);
    let warning = (ratio > POOR_FACTOR).then(|| {
        let mut reasons = Vec::new();
        if let Some(g) = g_rise.filter(|g| *g > G_RISE) {
            let remedy = if propagation == Propagation::Bridging {
                "which the fitted bridging law does not follow (widen the ranges of its bridging part, \
                 tau_bridge and g_bridge, or fit G₁ and G₂ from `reduce`'s initiation and plateau)"
            } else {
                "which a law with one G_c cannot follow (a trilinear bridging law, `law = \"trilinear\"`, \
                 or `reduce` for G along the crack)"
            };
            reasons.push(format!(
                "an R-curve: the record's G rises by {:.0} % from the peak on (CBT: G ∝ (P²δ)^(2/3)), {remedy}",
                100.0 * g
            ));
        }
        if let Some(c) = compliance_ratio.filter(|c| (c - 1.0).abs() > COMPLIANCE_MARGIN) {
            reasons.push(format!(
                "a wrong modulus or a₀: the fitted curve's initial compliance is {:+.0} % off the record's \
                 (`czm-fit calibrate` fits the modulus to the record)",
                100.0 * (c - 1.0)
            ));
        }
        reasons.push("a law the record does not follow (the bilinear shape, plasticity, a thick bond line)".into());
        format!(
            "the model does not describe the record: the final fit's RMS load residual {rms_residual_n:.3} N is \
             {ratio:.1} times the record's noise level {floor_n:.3} N (σ {noise_n:.3} N, at least 1 % of the peak; \
             more than {POOR_FACTOR} is a misfit). Likely: {}",
            reasons.join("; or ")
        )
    });
    Ok(FitQuality {
        noise_n,
        rms_residual_n,
        floor_n,
        ratio,
        g_rise,
        compliance_ratio,
        warning,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A beam-theory DCB record (compliance 0.04 mm/N to 100 N, then P ∝ δ^{-1/2} at
    /// constant G (P(a+Δ) and δ/P ∝ (a+Δ)³ fixed), times (δ/4)^k for an R-curve), with an
    /// alternating ±`noise` N.
    fn dcb(noise: f64, rising: f64) -> Vec<(f64, f64)> {
        (1..=300)
            .map(|j| {
                let d = 0.04 * j as f64;
                let p = if d <= 4.0 {
                    25.0 * d
                } else {
                    100.0 * (4.0 / d).sqrt() * (d / 4.0).powf(rising)
                };
                (d, p + if j % 2 == 0 { noise } else { -noise })
            })
            .collect()
    }

    #[test]
    fn a_fit_within_the_noise_is_not_poor() {
        let q = fit_quality(&dcb(1.0, 0.0), &dcb(0.0, 0.0), Propagation::OneToughness, None).unwrap();
        // alternating ±1 N: dev = ±2 N, so σ = 2·1.4826/√1.5 N; the residual is the noise
        assert!((q.noise_n - 2.0 * 1.4826 / 1.5f64.sqrt()).abs() < 1e-9, "{q:?}");
        assert!((q.rms_residual_n - 1.0).abs() < 1e-9 && q.ratio < 1.0, "{q:?}");
        // ±1 N at the 100 N peak moves G there by 4/3 %
        assert!(q.warning.is_none() && q.g_rise.unwrap().abs() < 0.02, "{q:?}");
    }

    #[test]
    fn an_r_curve_and_a_stiffer_model_are_named() {
        // the record's G rises (G ∝ (P²δ)^{2/3} ∝ δ^0.4), the model has one G_c
        let q = fit_quality(&dcb(0.2, 0.3), &dcb(0.0, 0.0), Propagation::OneToughness, None).unwrap();
        let w = q.warning.as_deref().unwrap();
        assert!(
            q.g_rise.unwrap() > G_RISE && w.contains("R-curve") && w.contains("one G_c"),
            "{q:?}"
        );
        assert!(!w.contains("modulus"), "{w}");
        // a bridging law is not told that it has one G_c
        let q = fit_quality(&dcb(0.2, 0.3), &dcb(0.0, 0.0), Propagation::Bridging, None).unwrap();
        let w = q.warning.as_deref().unwrap();
        assert!(
            w.contains("R-curve") && w.contains("bridging law") && !w.contains("one G_c"),
            "{w}"
        );
        // a model 30 % stiffer in the initial part
        let stiff: Vec<(f64, f64)> = dcb(0.0, 0.0).iter().map(|&(d, p)| (d / 1.3, p)).collect();
        let q = fit_quality(&dcb(0.2, 0.0), &stiff, Propagation::OneToughness, None).unwrap();
        let w = q.warning.as_deref().unwrap();
        assert!(w.contains("modulus") && !w.contains("R-curve"), "{w}");
        // ±0.2 N on the record's 10–50 N window moves its line's slope by about 0.1 %
        assert!((q.compliance_ratio.unwrap() * 1.3 - 1.0).abs() < 5e-3, "{q:?}");
    }
}
