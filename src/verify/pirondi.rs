//! Pirondi/Alfano DCB (§4.3, Fig. 6) at the paper's particle distributions, against the
//! independent finite-element reference curve.
use std::time::Instant;

use serde::Serialize;

use crate::cohesive::BilinearLaw;
use crate::par::Par;
use crate::solver::{relative_load_misfit, run, Curve, RunError, SetupStats};
use crate::specimen::DcbConfig;

/// The distributions (d_x, d_y, d_xc) of §4.3 \[mm\].
pub const PIRONDI_DISTRIBUTIONS: [[f64; 3]; 3] = [[1.0, 1.0, 0.1], [0.5, 1.0, 0.05], [0.5, 1.0, 0.01]];

/// One distribution's run.
#[derive(Clone, Debug, Serialize)]
pub struct DistributionRun {
    /// "d1", "d2", …
    pub name: String,
    /// (d_x, d_y, d_xc) \[mm\].
    pub spacing: [f64; 3],
    /// Peak load for the config's width \[N\].
    pub peak_load_n: f64,
    /// Peak load per unit width \[N/mm\].
    pub peak_load_n_per_mm: f64,
    /// Opening at the peak \[mm\].
    pub opening_at_peak_mm: f64,
    /// (P − P_ref)/P_ref.
    pub rel_err_peak_vs_reference: f64,
    /// E_f (Eq. 5.2) against the reference over its range, n = 100.
    pub e_f_vs_reference: f64,
    /// Largest energy-balance error along the curve.
    pub energy_balance_error: f64,
    /// Setup sizes and timings.
    pub setup: SetupStats,
    /// Setup + run wall time \[s\].
    pub seconds: f64,
    /// The curve.
    #[serde(skip)]
    pub curve: Curve,
}

/// Runs `base` at each spacing and compares with `reference` ((opening, load) pairs).
pub fn run_distributions(
    base: &DcbConfig,
    spacings: &[[f64; 3]],
    reference: &[(f64, f64)],
    par: Par,
    progress: &dyn Fn(),
) -> Result<Vec<DistributionRun>, RunError> {
    let p_ref = reference.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let law = BilinearLaw::new(base.cohesive_params()).map_err(|e| crate::error::InputError::Requirement {
        field: "cohesive",
        requirement: "a valid bilinear law",
        value: e.to_string(),
    })?;
    spacings
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mut cfg = base.clone();
            cfg.discretization.adherend = [s[0], s[1]];
            cfg.discretization.crack_path_dx = None;
            cfg.discretization.cohesive = s[2];
            let t0 = Instant::now();
            let model = cfg.build(par)?;
            let curve = run(&model, &law, &cfg.loading)?;
            let seconds = t0.elapsed().as_secs_f64();
            let peak = curve.peak().unwrap_or(curve.points[0]);
            progress();
            Ok(DistributionRun {
                name: format!("d{}", k + 1),
                spacing: *s,
                peak_load_n: peak.load_n,
                peak_load_n_per_mm: peak.load_n / cfg.specimen.width_mm,
                opening_at_peak_mm: peak.opening_mm,
                rel_err_peak_vs_reference: (peak.load_n - p_ref) / p_ref,
                e_f_vs_reference: relative_load_misfit(reference, &curve, 100).unwrap_or(f64::NAN),
                energy_balance_error: curve.energy_balance_error(),
                setup: model.stats(),
                seconds,
                curve,
            })
        })
        .collect()
}
