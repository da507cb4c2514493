//! The result of a forward run: load–displacement curve and what happened along it.
use serde::Serialize;

/// One converged load step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Load-line opening δ = δ₁ + δ₂ [mm].
    pub displacement_mm: f64,
    /// Load of the upper arm for the specimen width [N] (= `load1_n`).
    pub load_n: f64,
    /// Load-line displacement of the top arm δ₁ (upward) [mm].
    pub delta1_mm: f64,
    /// Load-line displacement of the bottom arm δ₂ (downward) [mm].
    pub delta2_mm: f64,
    /// Load of the bottom arm F₂ (downward) for the specimen width [N].
    pub load2_n: f64,
    /// Furthest fully failed point, from the load line [mm] (a₀ before any failure).
    pub crack_length_mm: f64,
    /// Furthest damaged point, from the load line [mm].
    pub process_zone_mm: f64,
    /// σ₁₁ at 0.01 mm ahead of the crack tip on the line [MPa] (NaN unless requested).
    pub t_stress_mpa: f64,
    /// Energy dissipated in the cohesive zone, for the specimen width [N·mm].
    pub dissipated_nmm: f64,
    /// Its mode I and mode II parts (split by the law's mode shares) [N·mm].
    pub dissipated_by_mode_nmm: [f64; 2],
    /// Energy per unit area (D_I, D_II) that the furthest failed point dissipated over its
    /// history [N/mm]; NaN before any point failed. A.14 makes D_I/G_Ic + D_II/G_IIc = 1 on
    /// proportional paths.
    pub tip_dissipated_n_per_mm: [f64; 2],
    /// External work ∫ (F₁ dδ₁ + F₂ dδ₂) for the specimen width [N·mm].
    pub external_work_nmm: f64,
    /// Length-weighted mean separation (δn, δs) over the cohesive line [mm].
    pub mean_separation_mm: [f64; 2],
    /// Newton iterations of the step.
    pub newton_iterations: usize,
    /// Whether the step was under opening (path-following) control.
    pub path_controlled: bool,
}

impl CurvePoint {
    /// Local mode mix at the crack tip: Ψ = atan √(D_II/D_I) of the energy the furthest
    /// failed point dissipated (the cohesive counterpart of Eq. 3.4) [degrees]; NaN before
    /// any point failed.
    pub fn tip_mixity_deg(&self) -> f64 {
        let [d_i, d_ii] = self.tip_dissipated_n_per_mm;
        if d_i.is_nan() {
            f64::NAN
        } else {
            crate::reduction::mixity_deg(d_i, d_ii)
        }
    }

    /// The unloaded state of a specimen with initial crack `a0` [mm].
    pub fn unloaded(a0: f64) -> Self {
        Self {
            displacement_mm: 0.0,
            load_n: 0.0,
            delta1_mm: 0.0,
            delta2_mm: 0.0,
            load2_n: 0.0,
            crack_length_mm: a0,
            process_zone_mm: a0,
            t_stress_mpa: f64::NAN,
            dissipated_nmm: 0.0,
            dissipated_by_mode_nmm: [0.0; 2],
            tip_dissipated_n_per_mm: [f64::NAN; 2],
            external_work_nmm: 0.0,
            mean_separation_mm: [0.0; 2],
            newton_iterations: 0,
            path_controlled: false,
        }
    }
}

/// Energy dissipated per unit of new crack area over a window of crack growth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GrowthWindow {
    /// Curve steps at its start and end.
    pub steps: [usize; 2],
    /// Crack length at the middle of the window [mm].
    pub crack_mm: f64,
    /// Mode I part [N/mm].
    pub g_i: f64,
    /// Mode II part [N/mm].
    pub g_ii: f64,
}

/// Solver statistics of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RunStats {
    /// Converged steps.
    pub steps: usize,
    /// Newton iterations, all steps.
    pub newton_iterations: usize,
    /// Step cuts after failed Newton solves.
    pub cutbacks: usize,
    /// Largest process zone (unknowns iterated on).
    pub max_active: usize,
    /// Points that failed completely.
    pub failed_points: usize,
    /// Per-parameter setup: dense LU of A = I + S diag(k) and M = A⁻¹S [s].
    pub seconds_parameter_setup: f64,
    /// Load stepping [s].
    pub seconds_stepping: f64,
}

/// A load–displacement curve with crack length, energies and statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Curve {
    /// Converged steps, starting at the unloaded state.
    pub points: Vec<CurvePoint>,
    /// Statistics.
    pub stats: RunStats,
}

impl Curve {
    /// The step of largest load.
    pub fn peak(&self) -> Option<CurvePoint> {
        self.points.iter().copied().max_by(|a, b| a.load_n.total_cmp(&b.load_n))
    }

    /// Largest relative energy-balance error |W − (½(F₁δ₁ + F₂δ₂) + D)| / W over the steps
    /// with W > 1 % of the final work (Clapeyron: the stored energy of the secant state).
    pub fn energy_balance_error(&self) -> f64 {
        let w_end = self.points.last().map_or(0.0, |p| p.external_work_nmm);
        self.points
            .iter()
            .filter(|p| p.external_work_nmm > 0.01 * w_end)
            .map(|p| {
                let stored = 0.5 * (p.load_n * p.delta1_mm + p.load2_n * p.delta2_mm);
                (p.external_work_nmm - stored - p.dissipated_nmm).abs() / p.external_work_nmm
            })
            .fold(0.0, f64::max)
    }

    /// The cohesive zone's energy release by mode over windows of crack growth: from the
    /// first step where the crack has grown (so that forming the process zone is not counted)
    /// and then from each window end to the first later step whose crack has grown by at
    /// least `min_advance_mm`, G_I, G_II = ΔD_I, ΔD_II / (B Δa) with the specimen width
    /// `width_mm` (B). In steady growth this is the energy per unit of new crack area.
    pub fn growth_energies(&self, width_mm: f64, min_advance_mm: f64) -> Vec<GrowthWindow> {
        let mut out = Vec::new();
        let Some(a0) = self.points.first().map(|p| p.crack_length_mm) else {
            return out;
        };
        let Some(first) = self.points.iter().position(|p| p.crack_length_mm > a0) else {
            return out;
        };
        let (mut start, mut start_step) = (&self.points[first], first);
        for (k, p) in self.points.iter().enumerate().skip(first + 1) {
            let da = p.crack_length_mm - start.crack_length_mm;
            if da >= min_advance_mm {
                let area = width_mm * da;
                out.push(GrowthWindow {
                    steps: [start_step, k],
                    crack_mm: 0.5 * (p.crack_length_mm + start.crack_length_mm),
                    g_i: (p.dissipated_by_mode_nmm[0] - start.dissipated_by_mode_nmm[0]) / area,
                    g_ii: (p.dissipated_by_mode_nmm[1] - start.dissipated_by_mode_nmm[1]) / area,
                });
                (start, start_step) = (p, k);
            }
        }
        out
    }

    /// Load at opening `d` by linear interpolation (None outside the curve).
    pub fn load_at(&self, d: f64) -> Option<f64> {
        let p = &self.points;
        let k = p
            .windows(2)
            .position(|w| w[0].displacement_mm <= d && d <= w[1].displacement_mm)?;
        let (a, b) = (p[k], p[k + 1]);
        let t = if b.displacement_mm > a.displacement_mm {
            (d - a.displacement_mm) / (b.displacement_mm - a.displacement_mm)
        } else {
            0.0
        };
        Some(a.load_n + t * (b.load_n - a.load_n))
    }
}

/// E_f of Eq. 5.2: ‖f_ref − f_num‖ / ‖f_ref‖ at `n` equally spaced openings over the range
/// of `reference` ((opening, load) pairs, increasing opening) that `curve` also covers.
/// None when the curves do not overlap.
pub fn relative_load_misfit(reference: &[(f64, f64)], curve: &Curve, n: usize) -> Option<f64> {
    let interp = |pts: &[(f64, f64)], d: f64| -> Option<f64> {
        let k = pts.windows(2).position(|w| w[0].0 <= d && d <= w[1].0)?;
        let (a, b) = (pts[k], pts[k + 1]);
        let t = if b.0 > a.0 { (d - a.0) / (b.0 - a.0) } else { 0.0 };
        Some(a.1 + t * (b.1 - a.1))
    };
    let lo = reference.first()?.0.max(curve.points.first()?.displacement_mm);
    let hi = reference.last()?.0.min(curve.points.last()?.displacement_mm);
    if hi <= lo || n < 2 {
        return None;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let d = lo + (hi - lo) * i as f64 / (n - 1) as f64;
        let (f_ref, f_num) = (interp(reference, d)?, curve.load_at(d)?);
        num += (f_ref - f_num).powi(2);
        den += f_ref * f_ref;
    }
    (den > 0.0).then(|| (num / den).sqrt())
}
