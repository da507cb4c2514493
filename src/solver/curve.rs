//! The result of a forward run: load–displacement curve and what happened along it.
use serde::Serialize;

use super::RunError;

/// One converged load step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Load-line opening δ = δ₁ + δ₂ \[mm\].
    pub opening_mm: f64,
    /// Load of the upper arm for the specimen width \[N\] (= `load1_n`).
    pub load_n: f64,
    /// Load-line displacement of the top arm δ₁ (upward) \[mm\].
    pub delta1_mm: f64,
    /// Load-line displacement of the bottom arm δ₂ (downward) \[mm\].
    pub delta2_mm: f64,
    /// Load of the bottom arm F₂ (downward) for the specimen width \[N\].
    pub load2_n: f64,
    /// Furthest fully failed point, from the load line \[mm\] (a₀ before any failure).
    pub crack_length_mm: f64,
    /// Furthest damaged point, from the load line \[mm\].
    pub process_zone_mm: f64,
    /// σ₁₁ at 0.01 mm ahead of the crack tip on the line \[MPa\] (NaN unless requested).
    pub t_stress_mpa: f64,
    /// Energy dissipated in the cohesive zone, for the specimen width \[N·mm\].
    pub dissipated_nmm: f64,
    /// Its mode I and mode II parts (split by the law's mode shares) \[N·mm\].
    pub dissipated_by_mode_nmm: [f64; 2],
    /// Energy per unit area (D_I, D_II) that the furthest failed point dissipated over its
    /// history \[N/mm\]; NaN before any point failed. A.14 makes D_I/G_Ic + D_II/G_IIc = 1 on
    /// proportional paths.
    pub tip_dissipated_n_per_mm: [f64; 2],
    /// External work ∫ (F₁ dδ₁ + F₂ dδ₂) for the specimen width \[N·mm\].
    pub external_work_nmm: f64,
    /// Length-weighted mean separation (δn, δs) over the cohesive line \[mm\].
    pub mean_separation_mm: [f64; 2],
    /// Newton iterations of the step.
    pub newton_iterations: usize,
    /// Whether the step was under opening (path-following) control.
    pub path_controlled: bool,
}

impl CurvePoint {
    /// The unloaded state of a specimen with initial crack `a0` \[mm\].
    pub fn unloaded(a0: f64) -> Self {
        Self {
            opening_mm: 0.0,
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
    /// Crack length at the middle of the window \[mm\].
    pub crack_mm: f64,
    /// Mode I part \[N/mm\].
    pub g_i: f64,
    /// Mode II part \[N/mm\].
    pub g_ii: f64,
}

/// Extent of the softening zone (points with 0 < d < 1) of one state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ProcessZone {
    /// From the first to the last softening point \[mm\].
    pub length_mm: f64,
    /// Separation nodes that carry it (of the segments that hold softening points).
    pub nodes: usize,
}

impl ProcessZone {
    /// The zone of the softening points given as (x, first node, last node): the span of
    /// their positions and of the nodes that interpolate them.
    pub fn of(points: impl Iterator<Item = (f64, usize, usize)>) -> Self {
        let mut ext: Option<([f64; 2], [usize; 2])> = None;
        for (x, a, b) in points {
            let e = ext.get_or_insert(([x, x], [a, b]));
            e.0 = [e.0[0].min(x), e.0[1].max(x)];
            e.1 = [e.1[0].min(a), e.1[1].max(b)];
        }
        ext.map_or_else(Self::default, |(x, n)| Self {
            length_mm: x[1] - x[0],
            nodes: n[1] - n[0] + 1,
        })
    }

    /// The longer of `self` and `other`.
    pub fn longer(self, other: Self) -> Self {
        if other.length_mm > self.length_mm {
            other
        } else {
            self
        }
    }

    /// Whether the zone is resolved by at least `required` nodes; the error names the
    /// spacing to use (`spacing_mm`: the current node spacing over the crack path).
    ///
    /// # Errors
    /// [`RunError::UnresolvedProcessZone`] when a grown crack's zone has fewer nodes.
    pub fn check(self, required: usize, spacing_mm: f64) -> Result<(), RunError> {
        if self.nodes == 0 || self.nodes >= required {
            return Ok(());
        }
        // the zone spans (nodes − 1) spacings: `required` nodes need (required − 1)
        let zone = self.length_mm.max(spacing_mm * (self.nodes.max(2) - 1) as f64);
        Err(RunError::UnresolvedProcessZone {
            length_mm: self.length_mm,
            nodes: self.nodes,
            required,
            spacing_mm,
            suggested_mm: zone / (required - 1) as f64,
        })
    }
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
    /// The developed process zone: the longest softening zone (0 < d < 1) seen once the
    /// crack had started to grow (zero length and no nodes if it never grew).
    pub process_zone: ProcessZone,
    /// Per-parameter setup: dense LU of A = I + S diag(k) and M = A⁻¹S \[s\].
    pub seconds_parameter_setup: f64,
    /// Load stepping \[s\].
    pub seconds_stepping: f64,
}

/// Direct sensitivities of a curve (`solver::sensitivity`): per curve point and law
/// parameter θ_j, the rates of the opening and of the load at the point's own control (the
/// prescribed λ of an opening-controlled step, the prescribed separation of a path-following
/// one), so that the curve as a function of θ is the polyline through (δ + δ̇ dθ, P + Ṗ dθ).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CurveSensitivity {
    /// The parameters: indices into the law's parameter vector.
    pub parameters: Vec<usize>,
    /// ∂δ/∂θ_j per point, row-major (point, parameter) [mm per unit of θ_j].
    pub opening: Vec<f64>,
    /// ∂P/∂θ_j per point, row-major (point, parameter) [N per unit of θ_j].
    pub load: Vec<f64>,
}

impl CurveSensitivity {
    /// (∂δ/∂θ_j, ∂P/∂θ_j) of point `k` for the parameter in position `j`.
    pub fn rate(&self, k: usize, j: usize) -> (f64, f64) {
        let i = k * self.parameters.len() + j;
        (self.opening[i], self.load[i])
    }
}

/// A load–displacement curve with crack length, energies and statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Curve {
    /// Converged steps, starting at the unloaded state.
    pub points: Vec<CurvePoint>,
    /// Statistics.
    pub stats: RunStats,
    /// Direct sensitivities, when the run was asked for them.
    pub sensitivity: Option<CurveSensitivity>,
}

impl Curve {
    /// The step of largest load.
    pub fn peak(&self) -> Option<CurvePoint> {
        self.points.iter().copied().max_by(|a, b| a.load_n.total_cmp(&b.load_n))
    }

    /// The (displacement, load) pairs of the curve along `abscissa`.
    pub fn along(&self, abscissa: Abscissa) -> Vec<(f64, f64)> {
        self.points.iter().map(|p| (abscissa.of(p), p.load_n)).collect()
    }

    /// The checks every finished run passes (SSPH and beam model alike): the process zone
    /// spans `params.min_process_zone_nodes` separation nodes of `node_spacing_mm` (the
    /// finest on the crack path) and the energy balance holds to `params.max_energy_error`.
    ///
    /// # Errors
    /// [`RunError::UnresolvedProcessZone`] or [`RunError::EnergyBalance`].
    pub fn check_trustworthy(&self, params: &super::SteppingParams, node_spacing_mm: f64) -> Result<(), RunError> {
        self.stats
            .process_zone
            .check(params.min_process_zone_nodes, node_spacing_mm)?;
        self.check_energy(params.max_energy_error)
    }

    /// Whether [`Self::energy_balance_error`] is within `tolerance` (1: always).
    ///
    /// # Errors
    /// [`RunError::EnergyBalance`] above it.
    pub fn check_energy(&self, tolerance: f64) -> Result<(), RunError> {
        let error = self.energy_balance_error();
        if tolerance < 1.0 && (error.is_nan() || error > tolerance) {
            return Err(RunError::EnergyBalance { error, tolerance });
        }
        Ok(())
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

    /// Load at opening `d` by linear interpolation on the first segment that contains it, as
    /// [`load_on_first_branch`] (None outside the curve).
    pub fn load_at(&self, d: f64) -> Option<f64> {
        let p = &self.points;
        let (k, t) = first_branch_segment(p, |q| q.opening_mm, d)?;
        Some(p[k].load_n + t * (p[k + 1].load_n - p[k].load_n))
    }
}

/// The load at `d` on the first segment of `pts` ((opening, load) pairs) that contains it:
/// the first branch of a curve that may snap back.
pub fn load_on_first_branch(pts: &[(f64, f64)], d: f64) -> Option<f64> {
    let (k, t) = first_branch_segment(pts, |p| p.0, d)?;
    Some(pts[k].1 + t * (pts[k + 1].1 - pts[k].1))
}

/// The first segment k of `pts` (openings by `opening`) that contains `d` and the position
/// t ∈ [0, 1] of `d` on it (0 on a segment of zero length).
fn first_branch_segment<T>(pts: &[T], opening: impl Fn(&T) -> f64, d: f64) -> Option<(usize, f64)> {
    let k = pts
        .windows(2)
        .position(|w| opening(&w[0]) <= d && d <= opening(&w[1]))?;
    let (a, b) = (opening(&pts[k]), opening(&pts[k + 1]));
    Some((k, if b > a { (d - a) / (b - a) } else { 0.0 }))
}

/// The rate of the load at the fixed opening `d` ([`load_on_first_branch`] of `pts`) along
/// one parameter, from the rates `rates` (δ̇, Ṗ) of the points: the derivative of the linear
/// interpolant through points that move with the parameter,
/// (1 − t) Ṗ_a + t Ṗ_b − s ((1 − t) δ̇_a + t δ̇_b), s the segment's slope. 0 outside.
pub fn load_rate_on_first_branch(pts: &[(f64, f64)], rates: &[(f64, f64)], d: f64) -> f64 {
    let Some((k, t)) = first_branch_segment(pts, |p| p.0, d) else {
        return 0.0;
    };
    let (a, b) = (pts[k], pts[k + 1]);
    let slope = if b.0 > a.0 { (b.1 - a.1) / (b.0 - a.0) } else { 0.0 };
    let (ra, rb) = (rates[k], rates[k + 1]);
    (1.0 - t) * ra.1 + t * rb.1 - slope * ((1.0 - t) * ra.0 + t * rb.0)
}

/// E_f of Eq. 5.2: ‖f_ref − f_num‖ / ‖f_ref‖ at `n` equally spaced openings over the range
/// of `reference` ((opening, load) pairs, increasing opening) that `curve` also covers.
/// None when the curves do not overlap.
pub fn relative_load_misfit(reference: &[(f64, f64)], curve: &Curve, n: usize) -> Option<f64> {
    relative_misfit_along(reference, &curve.along(Abscissa::Opening), n)
}

/// E_f of Eq. 5.2 between two curves of (displacement, load) pairs, `computed` against
/// `reference`, at `n` equally spaced displacements over the range both cover, each load on
/// its curve's first branch there. None when they do not overlap.
pub fn relative_misfit_along(reference: &[(f64, f64)], computed: &[(f64, f64)], n: usize) -> Option<f64> {
    let lo = reference.first()?.0.max(computed.first()?.0);
    let hi = reference.last()?.0.min(computed.last()?.0);
    if hi <= lo || n < 2 {
        return None;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        // clamped: lo + (hi − lo)·1 can round past hi
        let d = (lo + (hi - lo) * i as f64 / (n - 1) as f64).min(hi);
        let (f_ref, f_num) = (load_on_first_branch(reference, d)?, load_on_first_branch(computed, d)?);
        num += (f_ref - f_num).powi(2);
        den += f_ref * f_ref;
    }
    (den > 0.0).then(|| (num / den).sqrt())
}

/// The displacement a load–displacement curve is drawn and compared against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Abscissa {
    /// The load-line opening δ = δ₁ + δ₂ (mode I and mixed mode).
    Opening,
    /// The top arm's load-line displacement δ₁: pure mode II (R = −1), where the opening
    /// stays zero (the paper's Fig. 11 plots F against δ₁).
    TopArm,
}

impl Abscissa {
    /// The abscissa of a specimen of displacement ratio `ratio_r`: [`Abscissa::TopArm`] for
    /// pure mode II (R = −1), [`Abscissa::Opening`] otherwise.
    pub fn of_ratio(ratio_r: f64) -> Self {
        if ratio_r == -1.0 {
            Self::TopArm
        } else {
            Self::Opening
        }
    }

    /// Its value at `p` \[mm\].
    pub fn of(self, p: &CurvePoint) -> f64 {
        match self {
            Self::Opening => p.opening_mm,
            Self::TopArm => p.delta1_mm,
        }
    }

    /// The axis label of a plot.
    pub fn label(self) -> &'static str {
        match self {
            Self::Opening => "load-line opening δ₁ + δ₂ [mm]",
            Self::TopArm => "top arm's load-line displacement δ₁ [mm]",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_process_zone_spans_its_points_and_nodes() {
        let z = ProcessZone::of([(10.5, 4, 5), (12.0, 6, 7), (11.0, 5, 6)].into_iter());
        assert_eq!(
            z,
            ProcessZone {
                length_mm: 1.5,
                nodes: 4
            }
        );
        assert_eq!(ProcessZone::of(std::iter::empty()), ProcessZone::default());
        let longer = ProcessZone {
            length_mm: 3.0,
            nodes: 2,
        };
        assert_eq!(z.longer(longer), longer);
    }

    #[test]
    fn an_unresolved_zone_is_an_error_naming_a_spacing_that_resolves_it() {
        let z = ProcessZone {
            length_mm: 0.4,
            nodes: 2,
        };
        let e = z.check(5, 0.4).unwrap_err().to_string();
        assert!(e.contains("process zone 0.400 mm holds 2 separation nodes"), "{e}");
        // 5 nodes over 0.4 mm: 4 spacings of 0.1 mm
        assert!(e.contains("≤ 0.100 mm"), "{e}");
        assert!(z.check(2, 0.4).is_ok());
        assert!(ProcessZone::default().check(5, 0.4).is_ok(), "no growth, no check");
    }
}
