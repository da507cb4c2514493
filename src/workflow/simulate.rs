//! The forward run of a DCB case (`czm-fit simulate`): config, overrides and fitted
//! parameters in; the curve, its CBT mode mixity and the summary out.
//!
//! ```text
//! config.toml ─► --params fit.json… ─► --tau/--k0/--gic ─► validate ─► build (timed)
//!             ─► run (timed) ─► Curve ─► curve_mixity (CBT, Δ), MixitySummary, Eq. 6.1 locus
//!             ─► --band: the run with the sensitivities to the fit's parameters, runs at
//!                E (1 ± σ_E) ─► prediction_band (`analysis::band`), against the reference
//! ```
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use super::discretization::{check_discretization, DiscretizationCheck};
use super::plausibility::{mode_ii_default_warning, RecordCheck};
use super::record::checked_record;
use super::{ForwardKind, WorkflowError};
use crate::analysis::{curve_mixity, CurveMixity, MixitySummary};
use crate::analysis::{prediction_band, BandSources, LargeOpening, PredictionBand, BAND_OPENINGS};
use crate::cohesive::CohesiveParams;
use crate::error::InputError;
use crate::io::{
    apply_fitted_params, is_mode2_fit, read_dcb_config, read_fit_covariance, read_fit_specimen_modulus, RecordFormat,
};
use crate::par::Par;
use crate::reduction::{
    reduce_specimen, Beam, CleaningOptions, CleaningReceipt, ColumnNames, Locus, ReductionError, ReductionOptions,
    SpecimenReduction, TestRecords,
};
use crate::solver::{relative_misfit_along, Abscissa, Curve, CurvePoint, SetupStats};
use crate::specimen::{check_tolerance, DcbConfig, DcbDiscretization, LawFamily};

/// Summary of a simulation.
#[derive(Clone, Debug, Serialize)]
pub struct SimulationSummary {
    /// Config file.
    pub config: String,
    /// τ_cr, K₀, G_Ic used (of a trilinear law: τ₁, K₀, G₁ of its tip part).
    pub tau_mpa: f64,
    /// K₀ \[N/mm³\].
    pub k0_n_per_mm3: f64,
    /// G_Ic \[N/mm\].
    pub g_ic_n_per_mm: f64,
    /// The law's family ("bilinear", "trilinear").
    pub law: &'static str,
    /// The law's parameters by name ([`crate::cohesive::CohesiveLaw::parameter_names`]).
    pub law_parameters: std::collections::BTreeMap<&'static str, f64>,
    /// The whole bilinear law, both modes (absent for a trilinear law).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cohesive: Option<CohesiveParams>,
    /// What `--params` applied.
    pub params_from: Vec<String>,
    /// Peak load \[N\].
    pub peak_load_n: f64,
    /// The displacement the curve is drawn and compared against (`curve.png`, the reference):
    /// "opening" (δ₁ + δ₂), or "top_arm" (δ₁) in pure mode II, where the opening stays zero.
    pub abscissa: Abscissa,
    /// Opening at the peak \[mm\].
    pub opening_at_peak_mm: f64,
    /// Final crack length from the load line \[mm\].
    pub final_crack_length_mm: f64,
    /// Largest energy-balance error |W − ½Fδ − D|/W.
    pub energy_balance_error: f64,
    /// The forward model: "ssph" (the SSPH/MLPG DCB) or "beam" (the Timoshenko arm on the
    /// cohesive foundation, the fits' fast model).
    pub model: &'static str,
    /// Setup sizes and timings (particles, DOFs, interface unknowns) and the condition
    /// numbers of the moment matrices and the global systems (the SSPH model's; absent for
    /// the beam model).
    pub setup: Option<SetupStats>,
    /// Set when a condition number exceeds its threshold ([`SetupStats::conditioning_warning`]).
    pub conditioning_warning: Option<String>,
    /// What the inputs disagree on, in words (also printed as `warning: …`): a `--params`
    /// law fitted at another arm modulus than the config's.
    pub warnings: Vec<String>,
    /// Solver statistics (steps, Newton iterations, cutbacks, seconds).
    pub run: crate::solver::RunStats,
    /// Setup seconds.
    pub seconds_setup: f64,
    /// Run seconds (parameter setup and stepping).
    pub seconds_run: f64,
    /// CBT mode mixity against the cohesive zone's.
    pub mixity: MixitySummary,
    /// What the cleaning of the reference removed and changed (only with a reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub record_cleaning: Option<CleaningReceipt>,
    /// The reference against the specimen (only with a reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plausibility: Option<RecordCheck>,
    /// The spacings run and the tolerance they are for (`discretization.tolerance`).
    pub discretization: DcbDiscretization,
    /// The a-posteriori estimate of the discretization error (only with a tolerance).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub discretization_check: Option<DiscretizationCheck>,
    /// The curve against the reference (only with a reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceComparison>,
    /// Large openings: the curve's largest δ/a and the bias of the linear arm there
    /// ([`LargeOpening`]).
    pub large_opening: LargeOpening,
    /// The prediction band (only with `--band`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band: Option<BandSummary>,
}

/// What the prediction band of `simulate --band` holds and says (`band` of `summary.json`;
/// the band itself is `band.csv`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandSummary {
    /// The fit file whose covariance of ln θ the band propagates (None: the law taken as known).
    pub covariance_from: Option<String>,
    /// Its parameters, by name.
    pub parameters: Vec<String>,
    /// The relative standard deviation of the arm modulus (None: taken as known).
    pub modulus_sd: Option<f64>,
    /// The replicate specimens whose scatter the band holds (`--replicates`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replicates: Option<ReplicateSummary>,
    /// The peak load \[N\].
    pub peak_n: f64,
    /// 95 % interval of the peak load \[N\].
    pub peak_95_n: [f64; 2],
    /// Its coverage factor: 1.96, or Student's t at the Welch–Satterthwaite degrees of freedom
    /// with replicates.
    pub peak_factor_95: f64,
    /// The fraction of the reference's samples inside the 95 % band, over the openings the
    /// band covers (with a reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_inside: Option<f64>,
    /// How many samples that fraction is of.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_samples: Option<usize>,
    /// What the band leaves out.
    pub scope: &'static str,
}

/// The replicate specimens of a band (`band.replicates` of `summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplicateSummary {
    /// Their fit files.
    pub fits: Vec<String>,
    /// The arm modulus E₁ each ran with (its fit's) \[MPa\].
    pub adherend_modulus_mpa: Vec<f64>,
    /// Their peak loads on this config \[N\] (of the converged part of one that stopped early;
    /// one that stopped while its load still rose has no known peak, and `peak_95_n` is then
    /// unknown, null).
    pub peak_n: Vec<f64>,
    /// Where each stopped early \[mm\] (None: it ran to the end). The band ends at the first
    /// stop: beyond it a replicate's load, and so the scatter, is unknown.
    pub stopped_mm: Vec<Option<f64>>,
    /// Why each stopped early (the run's error).
    pub stopped_why: Vec<Option<String>>,
}

/// The scope of a band without replicates (module doc of `analysis::band`).
const BAND_SCOPE: &str = "the uncertainty of the law's fitted parameters and of the arm modulus, linearized; not the \
                          scatter between specimens in anything else (a0 datum, R-curve)";

/// The scope of a band with replicates.
const BAND_SCOPE_REPLICATES: &str = "a prediction interval for another specimen of the series: the scatter of the \
                                     replicates' curves on this config (their laws and arm moduli, Student's t at \
                                     their degrees of freedom) with the law's and the modulus' uncertainty; not the \
                                     scatter of the a0 datum";

/// The law's side of a band: the indices of the fit's parameters in the law, their values and
/// covariance, and the file it came from.
struct LawCovariance {
    from: String,
    names: Vec<String>,
    indices: Vec<usize>,
    theta: Vec<f64>,
    covariance: Vec<Vec<f64>>,
}

/// The covariance of the last `--params` file that has one, its parameters resolved against
/// `law`; None when none has.
fn law_covariance(
    job: &SimulateJob,
    law: &dyn crate::cohesive::CohesiveLaw,
) -> Result<Option<LawCovariance>, WorkflowError> {
    for path in job.params.iter().rev() {
        let Some((names, covariance)) = read_fit_covariance(path)? else {
            continue;
        };
        let law_names = law.parameter_names();
        let indices = (names.iter())
            .map(|n| {
                law_names
                    .iter()
                    .position(|l| l == n)
                    .ok_or_else(|| InputError::Requirement {
                        field: "--band",
                        requirement: "a fit whose parameters are the config's law's",
                        value: format!(
                            "{}: '{n}' (the law's parameters: {})",
                            path.display(),
                            law_names.join(", ")
                        ),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let values = law.parameters();
        return Ok(Some(LawCovariance {
            from: path.display().to_string(),
            theta: indices.iter().map(|&i| values[i]).collect(),
            names,
            indices,
            covariance,
        }));
    }
    Ok(None)
}

/// The arguments of a forward run (those of `czm-fit simulate`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulateJob {
    /// DCB case (TOML).
    pub config: PathBuf,
    /// τ_cr \[MPa\] instead of the config's (after `params`).
    pub tau: Option<f64>,
    /// K₀ \[N/mm³\] instead of the config's (after `params`).
    pub k0: Option<f64>,
    /// G_Ic \[N/mm\] instead of the config's (after `params`).
    pub gic: Option<f64>,
    /// Fits whose parameters replace the config's, in order: `fit.json` (mode I) or
    /// `fit_mode2.json` (mode II), see [`apply_fitted_params`].
    pub params: Vec<PathBuf>,
    /// A reference curve (`displacement_mm`, `load_N`, or as `format` maps it) to compare
    /// with.
    pub reference: Option<PathBuf>,
    /// How `reference` is laid out (separator, column map with units).
    pub format: RecordFormat,
    /// How `reference` is cleaned before the comparison.
    pub cleaning: CleaningOptions,
    /// Run even when the reference does not fit the specimen (`--skip-plausibility`).
    pub skip_plausibility: bool,
    /// Compute the T-stress along the curve (also switched on by the config).
    pub t_stress: bool,
    /// Relative peak-load error to choose the spacings for (`--tolerance`), replacing the
    /// config's spacings; with the config's `discretization.tolerance` or this, the run is
    /// checked on a coarser level.
    pub tolerance: Option<f64>,
    /// The forward model: the SSPH/MLPG DCB (the default) or the beam model (mode I only),
    /// e.g. to check a law fitted on the beam model on the model it was fitted with.
    pub model: ForwardKind,
    /// Compute the prediction band (`analysis::band`): from the covariance of the last
    /// `params` file that has one, and from `modulus_sd`.
    pub band: bool,
    /// Relative standard deviation of the arm modulus for the band (all moduli scaled
    /// together). Requirement: 0 < σ_E ≤ 0.5, only with `band`.
    pub modulus_sd: Option<f64>,
    /// Fits of single specimens of the series (`fit.json` each), run on this config with their
    /// own laws and arm moduli: the band then holds their scatter. Requirement: none or two
    /// or more, only with `band`; with `modulus_sd` only when they share one modulus (their
    /// own moduli carry its scatter otherwise).
    pub replicates: Vec<PathBuf>,
}

/// The comparison of a simulated curve with its reference (`reference` of `summary.json`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReferenceComparison {
    /// Relative difference of the peaks, P/P_ref − 1.
    #[serde(rename = "peak_rel_error")]
    pub peak_difference: f64,
    /// E_f of Eq. 5.2 over 100 displacements of the reference along the summary's `abscissa`
    /// (the opening; δ₁ in pure mode II), NaN, written null, when they do not overlap.
    pub e_f: f64,
    /// The displacements E_f compares over: the reference's range that the run covers \[mm\]
    /// (a reference that opens further than `loading.max_opening_mm` extends the run to its end).
    pub compared_mm: [f64; 2],
    /// The R-curve of the reference against the simulated one, both reduced alike
    /// ([`RCurveComparison::of`]); absent when the reference has no crack lengths (or fewer
    /// than three beyond a₀) or the simulated crack does not grow.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r_curve: Option<RCurveComparison>,
}

/// What `reduce` reads off one R-curve (the figures of [`RCurveComparison`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RCurveFigures {
    /// Δ of the curve's own C^(1/3)-against-a line \[mm\].
    pub delta_mm: f64,
    /// G_I at the first growth (VIS) \[N/mm\].
    pub initiation_g_n_per_mm: f64,
    /// Mean G_I over the plateau (±10 % of the median, the longest contiguous run) \[N/mm\].
    pub plateau_g_n_per_mm: f64,
    /// Crack extension a − a₀ where the plateau starts \[mm\]: how long the R-curve rises.
    pub plateau_start_extension_mm: f64,
}

impl RCurveFigures {
    fn of(r: &SpecimenReduction) -> Self {
        let a0 = r.points.first().map_or(f64::NAN, |p| p.a);
        let plateau_start = r.points.iter().find(|p| p.in_plateau).map_or(f64::NAN, |p| p.a);
        Self {
            delta_mm: r.delta,
            initiation_g_n_per_mm: r.initiation.first_growth.g_n_per_mm,
            plateau_g_n_per_mm: r.plateau_g_i.mean,
            plateau_start_extension_mm: plateau_start - a0,
        }
    }
}

/// The R-curve of a reference record (from its crack column) against the R-curve of the
/// simulated curve (from the simulated crack, the visible tip of the law), both reduced with
/// `reduce`'s rule ([`reduce_specimen`] with [`ReductionOptions::default`]): CBT in the
/// compliance form G_I = 3Fδ/(2B(a + Δ)) (Eq. 3.2 with C = δ/F, no modulus), Δ from each
/// curve's own C^(1/3)-against-a line, the first growth and the ±10 % plateau.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RCurveComparison {
    /// The reference record's figures.
    pub record: RCurveFigures,
    /// The simulated curve's figures.
    pub simulated: RCurveFigures,
}

impl RCurveComparison {
    /// Both reductions of `reference` and `simulated` on the specimen beam `beam`, or None when
    /// either has no R-curve (no crack lengths, fewer than three beyond a₀, no plateau).
    pub fn of(reference: &TestRecords, simulated: &Curve, beam: &Beam) -> Option<(Self, SpecimenReduction)> {
        let opts = ReductionOptions::default();
        let record = reduce_specimen(reference, beam, &opts).ok()?;
        let sim = reduce_specimen(&curve_records(simulated), beam, &opts).ok()?;
        let comparison = Self {
            record: RCurveFigures::of(&record),
            simulated: RCurveFigures::of(&sim),
        };
        Some((comparison, record))
    }
}

/// A curve as the records of a test, every step with its crack length, so that the simulated
/// curve is reduced as a record is: a mode I curve as a mode I record (F₁ = F₂ = the load,
/// δ₁ = δ/2), a curve whose arms carry different loads with its δ₁, F₁ and F₂ (a mixed-mode
/// record; it was taken as mode I, F₂ = F₁, which put its R-curve off the record's).
fn curve_records(curve: &Curve) -> TestRecords {
    let pts = &curve.points;
    let mixed = pts.iter().any(|p| p.load2_n != p.load_n);
    TestRecords {
        specimen: "simulated".into(),
        source: "simulated curve".into(),
        lines: (1..=pts.len()).collect(),
        opening: pts.iter().map(|p| p.opening_mm).collect(),
        delta1: pts
            .iter()
            .map(|p| if mixed { p.delta1_mm } else { 0.5 * p.opening_mm })
            .collect(),
        load1: pts.iter().map(|p| p.load_n).collect(),
        load2: pts.iter().map(|p| if mixed { p.load2_n } else { p.load_n }).collect(),
        crack_length: pts.iter().map(|p| Some(p.crack_length_mm)).collect(),
        columns: if mixed {
            ColumnNames::mixed()
        } else {
            ColumnNames::mode_i()
        },
        initial_window: None,
    }
}

/// A forward run and everything its files and log need.
#[derive(Debug)]
pub struct SimulationRun {
    /// The config as run (overrides applied).
    pub config: DcbConfig,
    /// The curve.
    pub curve: Curve,
    /// The point of largest load.
    pub peak: CurvePoint,
    /// Its CBT mode mixity, or why the curve cannot be reduced.
    pub mixity: Result<CurveMixity, ReductionError>,
    /// Eq. 6.1 of the law's G_Ic, G_IIc.
    pub locus: Locus,
    /// The summary (`summary.json`); `params_from` says what each fit file applied.
    pub summary: SimulationSummary,
    /// The reference curve, if one was given.
    pub reference: Option<Vec<(f64, f64)>>,
    /// The curve against the reference, if one was given.
    pub against_reference: Option<ReferenceComparison>,
    /// The reference's R-curve, (a − a₀ \[mm\], G = G_I + G_II \[N/mm\]) at its records beyond a₀, if it has
    /// one ([`RCurveComparison`]).
    pub reference_r_curve: Option<Vec<(f64, f64)>>,
    /// The law's opening traction against the opening (`law_curve`).
    pub law_curve: Vec<(f64, f64)>,
    /// The law's shear traction against the shear separation, for a curve with a mode II
    /// part (`law_curve`).
    pub shear_law_curve: Option<Vec<(f64, f64)>>,
    /// The prediction band (only with `band`).
    pub band: Option<PredictionBand>,
    /// The replicates' curves on this config (only with `replicates`).
    pub replicate_curves: Vec<Curve>,
}

/// The traction of `law` along a monotonic pure separation in `direction` (0: opening δn,
/// tn; 1: shear δs, ts) from 0 to 1.1 times its failure separation, at 400 evenly spaced
/// separations, 200 logarithmically spaced ones from a hundredth of its onset separation on (a
/// trilinear law's tip part softens within a few per cent of its bridging part's range, drawn
/// on a log axis in `law.png`) and at its onset separation (the kink).
pub fn law_curve(law: &dyn crate::cohesive::CohesiveLaw, direction: usize) -> Vec<(f64, f64)> {
    let (v0, end) = (law.onset_opening()[direction], 1.1 * law.failure_opening()[direction]);
    let mut openings: Vec<f64> = (0..=400).map(|i| end * i as f64 / 400.0).collect();
    let first = 0.01 * v0;
    openings.extend((0..=200).map(|i| first * (end / first).powf(i as f64 / 200.0)));
    openings.push(v0);
    openings.sort_by(f64::total_cmp);
    let mut state = crate::cohesive::LawState::INTACT;
    openings
        .into_iter()
        .map(|v| {
            let mut separation = [0.0; 2];
            separation[direction] = v;
            let r = law.respond(separation, state);
            state = r.state;
            (v, r.traction[direction])
        })
        .collect()
}

/// Runs the case of `job`: reads the config, applies `params`, then `tau`, `k0`, `gic` and
/// `t_stress`, validates, builds the model and runs it; reduces the curve's mode mixity
/// with corrected beam theory.
///
/// # Errors
/// [`WorkflowError::Io`] for an unreadable config, fit file or reference;
/// [`WorkflowError::Reduction`] when the cleaning refuses the reference;
/// [`WorkflowError::Implausible`] when it does not fit the specimen;
/// [`WorkflowError::Overrides`] when the overridden config is invalid; the build and run
/// errors. A run that stopped early ([`crate::solver::RunError::NoConvergence`],
/// [`crate::solver::RunError::PathNotCompleted`]) keeps its converged part:
/// [`WorkflowError::partial_curve`].
pub fn simulate(job: &SimulateJob) -> Result<SimulationRun, WorkflowError> {
    let mut cfg = read_dcb_config(&job.config)?;
    let mode_ii = (job.params.iter())
        .map(|p| is_mode2_fit(p))
        .collect::<Result<Vec<_>, _>>()?;
    for (wanted, mode) in [(false, "mode I fit.json"), (true, "mode II fit_mode2.json")] {
        let of_mode: Vec<String> = (job.params.iter().zip(&mode_ii))
            .filter(|(_, &m)| m == wanted)
            .map(|(p, _)| p.display().to_string())
            .collect();
        InputError::require(
            of_mode.len() <= 1,
            "--params",
            "at most one fit of each mode (a mode I fit.json and a mode II fit_mode2.json): a second would replace the first",
            format!("{} {mode}s: {}", of_mode.len(), of_mode.join(", ")),
        )?;
    }
    let params_from = job
        .params
        .iter()
        .map(|p| apply_fitted_params(p, &mut cfg.cohesive))
        .collect::<Result<Vec<_>, _>>()?;
    let mut warnings: Vec<String> = (job.params.iter().zip(&mode_ii))
        .filter(|(_, &m)| !m)
        .filter_map(|(p, _)| modulus_mismatch(p, &cfg))
        .collect();
    warnings.extend(mode_ii_default_warning(&cfg));
    // a flag that replaces a value of a --params law is said (params_from lists the fit's)
    let overrides = [
        ("--tau", "τ_cr", job.tau, &mut cfg.cohesive.tau_mpa),
        ("--k0", "K₀", job.k0, &mut cfg.cohesive.k0_n_per_mm3),
        ("--gic", "G_Ic", job.gic, &mut cfg.cohesive.g_ic_n_per_mm),
    ];
    for (flag, symbol, value, field) in overrides {
        let Some(value) = value else { continue };
        if !job.params.is_empty() && value != *field {
            warnings.push(format!(
                "{flag} {value} replaces the {symbol} {} of the --params law: the run is not the fitted law \
                 (params_from lists the fit's values)",
                crate::doe::significant(*field)
            ));
        }
        *field = value;
    }
    InputError::require(
        !(job.t_stress && job.model == ForwardKind::Beam),
        "--t-stress",
        "the SSPH model (the beam model has no stress field ahead of the tip)",
        "--model beam",
    )?;
    cfg.loading.t_stress |= job.t_stress;
    if let Some(t) = job.tolerance {
        check_tolerance(t, "--tolerance")?;
        cfg = cfg.with_tolerance_spacing(t);
    }
    cfg.validate().map_err(WorkflowError::Overrides)?;
    let abscissa = Abscissa::of_ratio(cfg.specimen.ratio_r);
    let (reference, record_cleaning, plausibility, reference_records) = match &job.reference {
        Some(p) => {
            let r = checked_record(
                p,
                &job.format,
                &job.cleaning,
                &cfg,
                "simulate --reference",
                job.skip_plausibility,
            )?;
            let curve = match abscissa {
                Abscissa::Opening => r.load_curve(),
                Abscissa::TopArm => r.arm_curve(),
            };
            (Some(curve), Some(r.receipt), Some(r.check), Some(r.records))
        }
        None => (None, None, None, None),
    };
    // a reference that opens further than the config's run: run to its end, as a fit does
    // (`DcbConfig::covering`), so that the comparison covers the whole record
    let reference_end = (reference.iter().flatten())
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max);
    if reference_end > cfg.loading.max_opening_mm && cfg.loading.max_arm_displacement_mm.is_none() {
        cfg = cfg.covering(reference_end);
    }
    let law = cfg.law()?;
    if let Some(sd) = job.modulus_sd {
        InputError::require(job.band, "--modulus-sd", "with --band (it is the band's)", sd)?;
        InputError::require(sd > 0.0 && sd <= 0.5, "--modulus-sd", "0 < σ_E ≤ 0.5 (relative)", sd)?;
    }
    let replicate_configs = replicate_configs(job, &cfg)?;
    let covariance = if job.band {
        law_covariance(job, law.as_ref())?
    } else {
        None
    };
    if job.band {
        InputError::require(
            covariance.is_some() || job.modulus_sd.is_some() || !job.replicates.is_empty(),
            "--band",
            "a --params fit.json with an uncertainty (result.uncertainty_basis), --modulus-sd or --replicates \
             (or several)",
            "none",
        )?;
    }
    // the run of `c`'s model with `law` and the sensitivities to the law parameters
    // `sensitivities`; the SSPH model's setup statistics, its setup time and the run's
    let forward = |c: &DcbConfig,
                   law: &dyn crate::cohesive::CohesiveLaw,
                   sensitivities: &[usize]|
     -> Result<(Curve, Option<SetupStats>, f64, f64), WorkflowError> {
        let t0 = Instant::now();
        let (curve, setup, seconds_setup) = match job.model {
            ForwardKind::Ssph => {
                let model = c.ssph_model(Par::default())?;
                let setup = t0.elapsed().as_secs_f64();
                let curve = model.run_with_sensitivities(law, &c.loading, sensitivities)?;
                (curve, Some(model.setup_stats()), setup)
            }
            ForwardKind::Beam => (
                (c.beam_model()?).run_with_sensitivities(law, &c.loading, sensitivities)?,
                None,
                0.0,
            ),
        };
        Ok((curve, setup, seconds_setup, t0.elapsed().as_secs_f64() - seconds_setup))
    };
    // the band's runs, independent of the main one and of each other, run beside it: the
    // runs at E (1 ± σ_E) of its modulus part, and the replicates, each with its own law and
    // modulus
    let mut configs = vec![cfg.clone()];
    if let Some(sd) = job.modulus_sd {
        for factor in [1.0 + sd, 1.0 - sd] {
            let mut c = cfg.clone();
            c.adherend = c.adherend.with_axial_modulus(factor * c.adherend.axial_modulus());
            configs.push(c);
        }
    }
    configs.extend(replicate_configs.iter().cloned());
    let laws = configs.iter().map(DcbConfig::law).collect::<Result<Vec<_>, _>>()?;
    let sensitivities = covariance.as_ref().map_or(&[][..], |c| &c.indices);
    let mut runs = crate::par::map_indexed(configs.len(), Par::default(), |i| {
        forward(&configs[i], laws[i].as_ref(), if i == 0 { sensitivities } else { &[] })
    })
    .into_iter();
    let (curve, setup, seconds_setup, seconds_run) = runs.next().expect("the main run")?;
    let modulus_runs = match job.modulus_sd {
        Some(_) => {
            let mut next = || runs.next().expect("the modulus runs").map(|r| r.0);
            Some((next()?, next()?))
        }
        None => None,
    };
    // a replicate that stops early keeps its converged part (the band ends where the first
    // one stops, and the summary says so)
    let (replicate_curves, replicate_stops): (Vec<Curve>, Vec<Option<String>>) = runs
        .map(|run| match run {
            Ok(run) => Ok((run.0, None)),
            Err(e) => match e.partial_curve() {
                Some(partial) => Ok((partial.clone(), Some(e.to_string()))),
                None => Err(e),
            },
        })
        .collect::<Result<Vec<_>, WorkflowError>>()?
        .into_iter()
        .unzip();
    let band = if job.band {
        Some(prediction_band(
            &curve,
            &BandSources {
                covariance_log: covariance.as_ref().map(|c| c.covariance.as_slice()),
                theta: covariance.as_ref().map_or(&[][..], |c| &c.theta),
                modulus: modulus_runs.as_ref().map(|(up, down)| (up, down)),
                replicates: (!replicate_curves.is_empty()).then_some(replicate_curves.as_slice()),
            },
            BAND_OPENINGS,
        )?)
    } else {
        None
    };
    let peak = curve.peak().ok_or(WorkflowError::EmptyCurve)?;
    let discretization_check = cfg
        .discretization
        .tolerance
        .map(|_| check_discretization(&cfg, &curve, |coarse| forward(coarse, law.as_ref(), &[]).map(|r| r.0)));
    let beam = cfg.cbt_beam()?;
    let mixity = curve_mixity(&curve, &beam, cfg.specimen.crack_correction_mm);
    let [g_ic, g_iic] = law.fracture_energy();
    let locus = Locus::new(g_ic, g_iic)?;
    let bilinear = (cfg.cohesive.law == LawFamily::Bilinear).then(|| cfg.cohesive_params());
    let r_curves = reference_records
        .as_ref()
        .and_then(|records| RCurveComparison::of(records, &curve, &beam));
    let reference_r_curve = r_curves.as_ref().map(|(_, record)| {
        let a0 = record.points.first().map_or(f64::NAN, |p| p.a);
        record
            .points
            .iter()
            .filter(|p| p.propagating)
            .map(|p| (p.a - a0, p.g_i + p.g_ii))
            .collect()
    });
    let against_reference = reference.as_deref().map(|r| {
        let p_ref = r.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        // the overlap that `relative_misfit_along` compares over
        let computed = curve.along(abscissa);
        let lo = r
            .first()
            .map_or(f64::NAN, |p| p.0)
            .max(computed.first().map_or(f64::NAN, |p| p.0));
        let hi = r
            .last()
            .map_or(f64::NAN, |p| p.0)
            .min(computed.last().map_or(f64::NAN, |p| p.0));
        ReferenceComparison {
            peak_difference: peak.load_n / p_ref - 1.0,
            e_f: relative_misfit_along(r, &computed, 100).unwrap_or(f64::NAN),
            compared_mm: [lo, hi],
            r_curve: r_curves.as_ref().map(|(c, _)| *c),
        }
    });
    let large_opening = LargeOpening::of(&curve, !cfg.kinematics.is_linear());
    let band_summary = band.as_ref().map(|b| {
        let inside = reference.as_deref().and_then(|r| b.inside_fraction(r));
        BandSummary {
            covariance_from: covariance.as_ref().map(|c| c.from.clone()),
            parameters: covariance.as_ref().map_or_else(Vec::new, |c| c.names.clone()),
            modulus_sd: job.modulus_sd,
            replicates: (!replicate_curves.is_empty()).then(|| ReplicateSummary {
                fits: job.replicates.iter().map(|p| p.display().to_string()).collect(),
                adherend_modulus_mpa: replicate_configs.iter().map(|c| c.adherend.axial_modulus()).collect(),
                peak_n: (replicate_curves.iter())
                    .map(|c| c.peak().map_or(f64::NAN, |p| p.load_n))
                    .collect(),
                stopped_mm: (replicate_curves.iter().zip(&replicate_stops))
                    .map(|(c, stop)| stop.as_ref().and_then(|_| c.points.last().map(|p| p.opening_mm)))
                    .collect(),
                stopped_why: replicate_stops.clone(),
            }),
            peak_n: b.peak_n,
            peak_95_n: b.peak_95_n(),
            peak_factor_95: b.peak_factor_95,
            reference_inside: inside.map(|i| i.0),
            reference_samples: inside.map(|i| i.1),
            scope: if replicate_curves.is_empty() {
                BAND_SCOPE
            } else {
                BAND_SCOPE_REPLICATES
            },
        }
    });
    if let Some(r) = band_summary.as_ref().and_then(|b| b.replicates.as_ref()) {
        warnings.extend(centre_off_replicates(peak.load_n, &r.peak_n));
    }
    let summary = SimulationSummary {
        config: job.config.display().to_string(),
        tau_mpa: cfg.cohesive.tau_mpa,
        k0_n_per_mm3: cfg.cohesive.k0_n_per_mm3,
        g_ic_n_per_mm: cfg.cohesive.g_ic_n_per_mm,
        law: law.name(),
        law_parameters: law.parameter_names().iter().copied().zip(law.parameters()).collect(),
        cohesive: bilinear,
        params_from,
        peak_load_n: peak.load_n,
        abscissa,
        opening_at_peak_mm: peak.opening_mm,
        final_crack_length_mm: curve.points.last().map_or(f64::NAN, |p| p.crack_length_mm),
        energy_balance_error: curve.energy_balance_error(),
        model: match job.model {
            ForwardKind::Ssph => "ssph",
            ForwardKind::Beam => "beam",
        },
        conditioning_warning: setup.as_ref().and_then(SetupStats::conditioning_warning),
        warnings,
        setup,
        run: curve.stats,
        seconds_setup,
        seconds_run,
        mixity: MixitySummary::new(&curve, &mixity, bilinear.map(|_| [g_ic, g_iic]), cfg.specimen.width_mm),
        record_cleaning,
        plausibility,
        discretization: cfg.discretization,
        discretization_check,
        reference: against_reference,
        large_opening,
        band: band_summary,
    };
    let shear_law_curve = (curve.points.iter())
        .any(|p| p.dissipated_by_mode_nmm[1] > 0.0)
        .then(|| law_curve(law.as_ref(), 1));
    Ok(SimulationRun {
        config: cfg,
        curve,
        peak,
        mixity,
        locus,
        summary,
        reference,
        against_reference,
        reference_r_curve,
        law_curve: law_curve(law.as_ref(), 0),
        shear_law_curve,
        band,
        replicate_curves,
    })
}

/// The warning for a mode I fit file whose law was fitted at another arm modulus than the
/// config's (`inputs.adherend_modulus_mpa`, e.g. calibrated by `--calibrate modulus`): a law
/// belongs to the modulus it was fitted at (docs/composites.md, "The series modulus"), and
/// `--params` applies the law, not the modulus. A joint fit ran its records at their own
/// moduli (`inputs.joint_records`): the config's must be within 0.1 % of one of them. None
/// for a file without the modulus, or a modulus within 0.1 %.
fn modulus_mismatch(path: &std::path::Path, cfg: &DcbConfig) -> Option<String> {
    let fitted = crate::io::read_fit_moduli(path).ok()?;
    let here = cfg.adherend.axial_modulus();
    let nearest = fitted
        .iter()
        .copied()
        .min_by(|a, b| (a / here - 1.0).abs().total_cmp(&(b / here - 1.0).abs()))?;
    let (lo, hi) = fitted
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &e| (l.min(e), h.max(e)));
    let at = if hi / lo - 1.0 > 1e-3 {
        format!("arm moduli of {lo:.0}–{hi:.0} MPa (its records' inputs.adherend_modulus_mpa)")
    } else {
        format!("an arm modulus of {nearest:.0} MPa (its inputs.adherend_modulus_mpa)")
    };
    ((nearest / here - 1.0).abs() > 1e-3).then(|| {
        format!(
            "the law of {} was fitted at {at}, this config's is {here:.0} MPa ({:+.1} % from the nearest): \
             --params applies the law, not the modulus, and a law belongs to the modulus it was fitted at; set \
             the config's modulus to the fit's to rerun the fit's specimen",
            path.display(),
            100.0 * (here / nearest - 1.0)
        )
    })
}

/// The warning for a band whose `--params` law, which stands for the replicates' mean
/// (docs/identification.md, "The scatter between specimens"), has a peak outside the 95 %
/// interval of that mean, x̄ ± t₀.₉₇₅(n − 1) s/√n of the replicates' peaks: the band is then
/// centred on a law the replicates do not support. None with fewer than two finite peaks.
fn centre_off_replicates(centre_peak: f64, replicate_peaks: &[f64]) -> Option<String> {
    let n = replicate_peaks.len();
    if n < 2 || !replicate_peaks.iter().all(|p| p.is_finite()) {
        return None;
    }
    let mean = replicate_peaks.iter().sum::<f64>() / n as f64;
    let s = (replicate_peaks.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let half = crate::analysis::t_95((n - 1) as f64) * s / (n as f64).sqrt();
    ((centre_peak - mean).abs() > half).then(|| {
        format!(
            "the --params law's peak {centre_peak:.1} N lies outside the replicates' mean peak {mean:.1} ± {half:.1} N \
             (95 %, {n} replicates): the band takes that law for the replicates' mean, which they do not support; \
             fit the law to these specimens (a joint fit) or take replicates of the law's series"
        )
    })
}

/// The configs of `job`'s replicates: `cfg` (the run's, overrides and extent applied) with each
/// replicate fit's law and arm modulus (all moduli scaled together).
///
/// # Errors
/// [`InputError::Requirement`] for replicates without `--band`, a single one, or with
/// `--modulus-sd` while their moduli differ; the fit files' read errors; an invalid config.
fn replicate_configs(job: &SimulateJob, cfg: &DcbConfig) -> Result<Vec<DcbConfig>, WorkflowError> {
    if job.replicates.is_empty() {
        return Ok(Vec::new());
    }
    let n = job.replicates.len();
    InputError::require(job.band, "--replicates", "with --band (they widen it)", n)?;
    InputError::require(n >= 2, "--replicates", "two fits or more (a sample variance)", n)?;
    if let Some((_, k)) = super::repeated_file(&job.replicates) {
        return Err(InputError::Requirement {
            field: "--replicates",
            requirement: "each fit once (every replicate is a specimen of its own)",
            value: format!("{} is given twice", job.replicates[k].display()),
        }
        .into());
    }
    let configs = (job.replicates.iter())
        .map(|path| {
            let mut c = cfg.clone();
            apply_fitted_params(path, &mut c.cohesive)?;
            InputError::require(
                c.cohesive.law == cfg.cohesive.law,
                "--replicates",
                "fits of the run's law family (a replicate's scatter is of the same law's parameters)",
                format!(
                    "{}: {:?} against the run's {:?}",
                    path.display(),
                    c.cohesive.law,
                    cfg.cohesive.law
                ),
            )?;
            c.adherend = c.adherend.with_axial_modulus(read_fit_specimen_modulus(path)?);
            c.validate().map_err(WorkflowError::Overrides)?;
            Ok(c)
        })
        .collect::<Result<Vec<_>, WorkflowError>>()?;
    let moduli: Vec<f64> = configs.iter().map(|c| c.adherend.axial_modulus()).collect();
    let shared = moduli.iter().all(|e| (e - moduli[0]).abs() <= 1e-9 * moduli[0]);
    if let Some(sd) = job.modulus_sd {
        InputError::require(
            shared,
            "--modulus-sd",
            "replicates that share one arm modulus (theirs differ, and their scatter is the modulus')",
            format!("{sd} with moduli {moduli:.0?} MPa"),
        )?;
    }
    Ok(configs)
}

#[cfg(test)]
mod tests {
    use super::centre_off_replicates;

    /// Replicates' peaks 100, 104, 108 N (mean 104, s 4, t₀.₉₇₅(2) = 4.303: ± 9.94 N): a centre
    /// at 110 N is supported, one at 115 N is not; fewer than two peaks, or a run that stopped
    /// without a peak, give no verdict.
    #[test]
    fn a_band_centre_outside_the_replicates_mean_interval_is_named() {
        let peaks = [100.0, 104.0, 108.0];
        assert!(centre_off_replicates(110.0, &peaks).is_none());
        let w = centre_off_replicates(115.0, &peaks).unwrap();
        assert!(
            w.contains("115.0 N") && w.contains("104.0 ± 9.9 N") && w.contains("3 replicates"),
            "{w}"
        );
        assert!(centre_off_replicates(200.0, &[100.0]).is_none());
        assert!(centre_off_replicates(200.0, &[100.0, f64::NAN]).is_none());
    }
}
