//! The mode II identification of §5.2 (`czm-fit fit-mode2`): τ_II by E_f over the nearly
//! linear part of a record, K₀_II and G_IIc fixed (from the config, the job, the adhesive's
//! shear modulus or a `reduce` summary).
//!
//! ```text
//! K₀_II = G_a / t = E_a / (2 (1 + ν_a)) / t      (--k0-ii-from-shear)
//! ```
use std::path::PathBuf;
use std::time::Instant;

use super::plausibility::RecordCheck;
use super::record::checked_record;
use super::{with_identification_threads, ParamRange, Progress, WorkflowError};
use crate::doe::{
    fit_mode2 as fit_tau_ii, fit_quality, DcbMode2Forward, FitQuality, Mode2Fit, Mode2Options, Propagation,
};
use crate::error::InputError;
use crate::io::{giic_from_summary, read_dcb_config, IoError, RecordFormat};
use crate::par::Par;
use crate::reduction::{CleaningOptions, CleaningReceipt};
use crate::solver::Curve;
use crate::specimen::DcbConfig;

/// The paper's specimen in pure mode II (a₀ = 80, vise clamp), embedded.
const DEFAULT_SPECIMEN: &str = include_str!("../../configs/mode2_a80.toml");

/// Where K₀_II comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum K0iiSource {
    /// The config's `cohesive.k0_ii_n_per_mm3`.
    Config,
    /// This value \[N/mm³\].
    Given(f64),
    /// G_a/t of the adhesive layer: Young's modulus E_a \[MPa\], Poisson's ratio ν_a and
    /// thickness t \[mm\]. Requirement: E_a > 0, 0 ≤ ν_a < 0.5, t > 0.
    Shear {
        /// E_a \[MPa\].
        e_mpa: f64,
        /// ν_a.
        nu: f64,
        /// t \[mm\].
        t_mm: f64,
    },
}

/// Where G_IIc comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum GiicSource {
    /// The config's `cohesive.g_iic_n_per_mm`.
    Config,
    /// This value \[N/mm\].
    Given(f64),
    /// The pooled mode II plateau of a `czm-fit reduce` summary.json.
    Summary(PathBuf),
}

/// The arguments of a mode II fit (those of `czm-fit fit-mode2`).
#[derive(Clone, Debug, PartialEq)]
pub struct Mode2Job {
    /// Mode II record `delta1_mm,delta2_mm,load1_N,load2_N`; the top arm's δ₁, F₁ are fitted.
    pub exp: PathBuf,
    /// How `exp` is laid out (separator, column map with units: `delta1`, `delta2`,
    /// `load1`, `load2`); the default reads the fixed column names.
    pub format: RecordFormat,
    /// How `exp` is cleaned before it is fitted.
    pub cleaning: CleaningOptions,
    /// DCB case with `specimen.ratio_r = −1`; None: `configs/mode2_a80.toml`, embedded.
    pub config: Option<PathBuf>,
    /// K₀_II.
    pub k0_ii: K0iiSource,
    /// G_IIc.
    pub giic: GiicSource,
    /// Search interval of τ_II \[MPa\]. Requirement: 0 < low < high.
    pub tau_range: ParamRange,
    /// Secant-stiffness drop that ends the nearly linear part. Requirement: 0 < drop < 0.5.
    pub secant_drop: f64,
    /// Run even when the record does not fit the specimen (`--skip-plausibility`).
    pub skip_plausibility: bool,
}

/// A mode II fit and what its files need.
#[derive(Clone, Debug)]
pub struct Mode2Run {
    /// The whole record (δ₁, F₁), cleaned.
    pub record: Vec<(f64, f64)>,
    /// What the cleaning of the record removed and changed.
    pub record_cleaning: CleaningReceipt,
    /// The record against the specimen.
    pub plausibility: RecordCheck,
    /// The fit.
    pub fit: Mode2Fit,
    /// The full curve at the fitted τ_II.
    pub fitted: Curve,
    /// The fitted curve against the record's noise, over the fit range.
    pub fit_quality: FitQuality,
    /// What the plausibility check and the fit quality warn about.
    pub warnings: Vec<String>,
    /// K₀_II used \[N/mm³\].
    pub k0_ii: f64,
    /// G_IIc used \[N/mm\].
    pub g_iic: f64,
    /// The inputs as `fit_mode2.json` records them (sources of K₀_II and G_IIc, options).
    pub inputs: serde_json::Value,
    /// Wall time of the job \[s\].
    pub seconds: f64,
}

/// Fits τ_II to the nearly linear part of `job.exp`; one progress stage of one step (the
/// model build, the τ_II scan and Brent's refinement). Follows
/// [`with_identification_threads`] (the scan runs its τ_II values in parallel).
///
/// # Errors
/// [`WorkflowError`]: an unreadable record, config or summary; a record that the cleaning
/// refuses or that does not fit the specimen ([`WorkflowError::Implausible`]); shear
/// properties or a
/// config outside their ranges ([`WorkflowError::Overrides`]); the fit's requirements
/// (range, record); a model that cannot be built or run.
///
/// # References
/// §5.2, Fig. 11.
pub fn fit_mode2(job: &Mode2Job, progress: &dyn Progress) -> Result<Mode2Run, WorkflowError> {
    let t0 = Instant::now();
    // the search's own options, named as the command line names them, before anything is read
    let [lo, hi] = job.tau_range.bounds();
    InputError::require(
        lo > 0.0 && lo < hi && hi.is_finite(),
        "--tau-range",
        "0 < low < high [MPa]",
        format!("{lo},{hi}"),
    )?;
    InputError::require(
        job.secant_drop > 0.0 && job.secant_drop < 0.5,
        "--secant-drop",
        "0 < drop < 0.5",
        job.secant_drop,
    )?;
    let mut cfg = match &job.config {
        Some(p) => read_dcb_config(p)?,
        None => toml::from_str::<DcbConfig>(DEFAULT_SPECIMEN).map_err(|e| IoError::Invalid {
            file: "embedded mode2_a80".into(),
            message: e.to_string(),
        })?,
    };
    let k0_source = match job.k0_ii {
        K0iiSource::Shear { e_mpa, nu, t_mm } => {
            InputError::require(
                e_mpa > 0.0 && (0.0..0.5).contains(&nu) && t_mm > 0.0,
                "adhesive (E, ν, t) for K₀_II = G/t",
                "E > 0, 0 ≤ ν < 0.5, t > 0",
                format!("{e_mpa}, {nu}, {t_mm}"),
            )?;
            cfg.cohesive.k0_ii_n_per_mm3 = Some(e_mpa / (2.0 * (1.0 + nu)) / t_mm);
            format!("G/t of the adhesive (E {e_mpa}, ν {nu}, t {t_mm})")
        }
        K0iiSource::Given(k) => {
            cfg.cohesive.k0_ii_n_per_mm3 = Some(k);
            "command line".into()
        }
        K0iiSource::Config => "config".into(),
    };
    let g_source = match &job.giic {
        GiicSource::Summary(p) => {
            cfg.cohesive.g_iic_n_per_mm = Some(giic_from_summary(p)?);
            format!("reduce summary {}", p.display())
        }
        GiicSource::Given(g) => {
            cfg.cohesive.g_iic_n_per_mm = Some(*g);
            "command line".into()
        }
        GiicSource::Config => "config".into(),
    };
    cfg.validate().map_err(WorkflowError::Overrides)?;
    let checked = checked_record(
        &job.exp,
        &job.format,
        &job.cleaning,
        &cfg,
        "fit-mode2",
        job.skip_plausibility,
    )?;
    let record = checked.arm_curve();
    let (record_cleaning, plausibility) = (checked.receipt, checked.check);
    let opts = Mode2Options {
        tau_bounds: job.tau_range.bounds(),
        secant_drop: job.secant_drop,
        ..Mode2Options::default()
    };
    progress.stage("mode II fit (building the model, then the τ_II scan and Brent)", 1);
    with_identification_threads(Par::default(), || {
        let model = DcbMode2Forward::from_config(&cfg, Par::default())?;
        let fit = fit_tau_ii(&model, &record, &opts).map_err(|error| WorkflowError::Experiment {
            file: job.exp.display().to_string(),
            error,
        })?;
        let fitted = model.full_curve(fit.tau_ii_mpa)?;
        let in_range: Vec<(f64, f64)> = (record.iter().copied())
            .filter(|p| p.0 <= fit.range.end_delta1_mm)
            .collect();
        let arm: Vec<(f64, f64)> = fitted.points.iter().map(|q| (q.delta1_mm, q.load_n)).collect();
        let fit_quality =
            fit_quality(&in_range, &arm, Propagation::Absent, checked.records.initial_window).map_err(|error| {
                WorkflowError::Experiment {
                    file: job.exp.display().to_string(),
                    error,
                }
            })?;
        let mut warnings = plausibility.warnings.clone();
        warnings.extend(fit_quality.warning.clone());
        warnings.extend(search_bound_warning(&fit));
        progress.tick();
        let p = model.params();
        let seconds = t0.elapsed().as_secs_f64();
        let inputs = serde_json::json!({
            "experiment": job.exp.display().to_string(),
            "config": job.config.as_ref().map_or("embedded mode2_a80".to_string(), |c| c.display().to_string()),
            "k0_ii_n_per_mm3": p.k0_ii,
            "k0_ii_source": k0_source,
            "g_iic_n_per_mm": p.g_iic,
            "g_iic_source": g_source,
            "options": opts,
            "seconds": seconds,
        });
        Ok(Mode2Run {
            record,
            record_cleaning,
            plausibility,
            fit,
            fitted,
            fit_quality,
            warnings,
            k0_ii: p.k0_ii,
            g_iic: p.g_iic,
            inputs,
            seconds,
        })
    })
}

/// The warning for a mode II fit whose interval reaches an end of the searched τ_II range:
/// the record's optimum (at the bound itself) or its 95 % interval lies beyond it, so the
/// estimate is the range's, not the record's. None when the interval closes inside it.
fn search_bound_warning(fit: &crate::doe::Mode2Fit) -> Option<String> {
    let [lo, hi] = fit.tau_bounds;
    let open: Vec<String> = (fit.interval_open.iter().zip([("lower", lo), ("upper", hi)]))
        .filter(|(&o, _)| o)
        .map(|(_, (side, v))| format!("its {side} bound {v:.2} MPa"))
        .collect();
    (!open.is_empty()).then(|| {
        format!(
            "τ_II's 95 % interval reaches the searched range at {} (τ_II = {:.3} MPa): the record supports values \
             beyond it; widen --tau-range (up to the law's limit √(2 G_IIc K₀_II))",
            open.join(" and "),
            fit.tau_ii_mpa
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::doe::{LinearRange, Mode2Fit};

    #[test]
    fn an_interval_at_the_searched_range_is_warned_of() {
        let fit = |open: [bool; 2]| Mode2Fit {
            tau_ii_mpa: 30.0,
            e_f: 0.01,
            range: LinearRange {
                k_init_n_per_mm: 1000.0,
                end_delta1_mm: 1.0,
                records: 50,
                ended_by: "peak",
            },
            tau_bounds: [30.0, 50.0],
            interval_95_mpa: [30.0, 31.4],
            interval_open: open,
            evaluations: Vec::new(),
        };
        let w = search_bound_warning(&fit([true, false])).unwrap();
        assert!(
            w.contains("its lower bound 30.00 MPa") && w.contains("--tau-range"),
            "{w}"
        );
        assert!(search_bound_warning(&fit([false, false])).is_none());
    }
}
