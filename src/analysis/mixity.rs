//! The mode mixity of a simulated curve: the CBT reduction of its arm loads (Eqs. 3.1–3.4)
//! against the cohesive zone's own mode split, and A.14 at the crack tip.
//!
//! ```text
//! Ψ_tip  = atan √(D_II/D_I) of the energy the furthest failed point dissipated  (cf. Eq. 3.4)
//! Ψ_rate = atan √(ΔD_II/ΔD_I) over windows of GROWTH_WINDOW_MM of crack growth
//! A.14   : |D_I/G_Ic + D_II/G_IIc − 1| of the crack-tip point
//! ```
use serde::Serialize;

use super::{CurveMixity, DeltaSource};
use crate::reduction::{mixity_deg, ReductionError};
use crate::solver::{Curve, CurvePoint};

/// Local mode mix at the crack tip of `point`: Ψ = atan √(D_II/D_I) of the energy the
/// furthest failed point dissipated (the cohesive counterpart of Eq. 3.4) \[degrees\]; NaN
/// before any point failed.
pub fn tip_mixity_deg(point: &CurvePoint) -> f64 {
    let [d_i, d_ii] = point.tip_dissipated_n_per_mm;
    if d_i.is_nan() {
        f64::NAN
    } else {
        mixity_deg(d_i, d_ii)
    }
}

/// The CBT mode mixity of a simulated curve against the cohesive zone's own (summary.json).
#[derive(Clone, Debug, Serialize)]
pub struct MixitySummary {
    /// Δ used by Eqs. 3.2–3.3 \[mm\]; NaN with `note` when the curve could not be reduced.
    pub delta_mm: f64,
    /// `given` or `fitted`.
    pub delta_source: Option<DeltaSource>,
    /// R² of the C^{1/3} line of a fitted Δ.
    pub fit_r2: Option<f64>,
    /// Range of the CBT Ψ (Eq. 3.4) over the steps where the crack grew \[degrees\].
    pub psi_range_deg: [f64; 2],
    /// Mean and largest |Ψ_CBT − Ψ_rate| over growth windows \[degrees\], Ψ_rate being the mode
    /// mix of the energy the cohesive zone releases per unit of crack growth (the local
    /// G_II/G_I) and Ψ_CBT the window's mean.
    pub psi_rate_difference_deg: [f64; 2],
    /// Mean and largest |Ψ_CBT − Ψ_tip| over the growth steps \[degrees\], Ψ_tip being the mode
    /// mix of the energy the crack-tip point dissipated over its history.
    pub psi_tip_difference_deg: [f64; 2],
    /// Largest |D_I/G_Ic + D_II/G_IIc − 1| of the crack-tip point over the growth steps
    /// (A.14; exact on proportional local paths); NaN for a bridging law.
    pub max_a14_deviation: f64,
    /// Why the CBT mixity is missing, if it is.
    pub note: Option<String>,
}

/// Mean and largest of `v` ([NaN, NaN] when empty).
fn mean_max(v: impl Iterator<Item = f64>) -> [f64; 2] {
    let (mut sum, mut max, mut n) = (0.0, 0.0_f64, 0);
    for x in v {
        sum += x;
        max = max.max(x);
        n += 1;
    }
    if n == 0 {
        [f64::NAN; 2]
    } else {
        [sum / n as f64, max]
    }
}

impl MixitySummary {
    /// Compares the CBT mixity (or the error that prevented it) with the cohesive zone's;
    /// `tip_energy` = (G_Ic, G_IIc) of A.14 at the crack tip, `None` for a law whose cracked
    /// point still carries traction (a bridging law: the A.14 deviation is then NaN).
    pub fn new(
        curve: &Curve,
        mixity: &Result<CurveMixity, ReductionError>,
        tip_energy: Option<[f64; 2]>,
        width_mm: f64,
    ) -> Self {
        let a0 = curve.points.first().map_or(f64::NAN, |p| p.crack_length_mm);
        let growing = || {
            curve
                .points
                .iter()
                .enumerate()
                .filter(move |(_, p)| p.crack_length_mm > a0)
        };
        let max_a14_deviation = match tip_energy {
            Some([g_ic, g_iic]) => growing()
                .map(|(_, p)| {
                    let [d_i, d_ii] = p.tip_dissipated_n_per_mm;
                    (d_i / g_ic + d_ii / g_iic - 1.0).abs()
                })
                .fold(f64::NAN, f64::max),
            None => f64::NAN,
        };
        let mut summary = Self {
            delta_mm: f64::NAN,
            delta_source: None,
            fit_r2: None,
            psi_range_deg: [f64::NAN; 2],
            psi_rate_difference_deg: [f64::NAN; 2],
            psi_tip_difference_deg: [f64::NAN; 2],
            max_a14_deviation,
            note: None,
        };
        let m = match mixity {
            Ok(m) => m,
            Err(e) => {
                summary.note = Some(format!("no CBT mode mixity: {e}"));
                return summary;
            }
        };
        let psi = |k: usize| m.steps[k].psi_deg;
        let range = growing().fold([f64::INFINITY, f64::NEG_INFINITY], |r, (k, _)| {
            [r[0].min(psi(k)), r[1].max(psi(k))]
        });
        let windows = curve.growth_energies(width_mm, GROWTH_WINDOW_MM);
        Self {
            delta_mm: m.delta_mm,
            delta_source: Some(m.delta_source),
            fit_r2: m.fit_r2,
            psi_range_deg: if range[0].is_finite() { range } else { [f64::NAN; 2] },
            psi_rate_difference_deg: mean_max(windows.iter().map(|w| {
                let [s, e] = w.steps;
                let cbt = (s + 1..=e).map(psi).sum::<f64>() / (e - s) as f64;
                (cbt - mixity_deg(w.g_i, w.g_ii)).abs()
            })),
            psi_tip_difference_deg: mean_max(growing().map(|(k, p)| (psi(k) - tip_mixity_deg(p)).abs())),
            ..summary
        }
    }
}

/// Crack growth over which the cohesive zone's energy per crack area is averaged \[mm\]
/// (a few traction points at the default 0.25 mm spacing, so that one point failing does
/// not make the window).
pub const GROWTH_WINDOW_MM: f64 = 2.0;
