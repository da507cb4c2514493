//! The mode I identification jobs of §5.1: one fit (`czm-fit --exp`), a λ sweep (Table 3,
//! `czm-fit sweep`), a fit per particle distribution of Table 2 (Table 4,
//! `czm-fit sweep --distributions`), and the thread policy every identification job follows.
//!
//! ```text
//! FitJob ─► config (file or embedded §5.1 specimen, G_Ic override, covering the record)
//!        ─► record (format, cleaning with its receipt, plausibility against the config)
//!        ─► TargetCurve
//!        ─► ModeIForward (SSPH or beam), FitOptions (region, design)
//!        ─► doe::fit / doe::sweep with one RunCache ─► FitRun, SweepRun, DistributionFit
//! ```
use std::path::PathBuf;
use std::time::Instant;

use super::calibrate::{calibrate_config, forward_model};
use super::discretization::{check_discretization, DiscretizationCheck};
use super::fixed::{apply_fixed, FixedParameter};
use super::plausibility::RecordCheck;
use super::record::checked_record;
use super::{Progress, WorkflowError};
use crate::analysis::{Calibration, CalibrationTarget, CALIBRATION_WINDOW};
use crate::doe::config_law;
use crate::doe::{
    check_lambda, fit as fit_at, fit_quality, sweep as sweep_at, CcdKind, Core, DesignFailure, Factor, FitError,
    FitOptions, FitQuality, FitResult, ForwardModel, ModeIForward, Prior, Refinement, Region, RunCache, RunStoreChoice,
    Scale, Target, TargetCurve, K0_I, TAU_I,
};
use crate::error::InputError;
use crate::io::{gic_from_summary, read_dcb_config, record_label, IoError, RecordFormat};
use crate::par::Par;
use crate::reduction::{CleaningOptions, CleaningReceipt};
use crate::solver::Curve;
use crate::specimen::{check_tolerance, DcbConfig, COARSE_RATIO, SQUARE_PEAK_ORDER};
use crate::workflow::{FactorSpec, ParamRange};

/// The paper's §5.1 specimen (a₀ = 50, G_Ic = 0.4663, zero thickness), used without a config.
const DEFAULT_SPECIMEN: &str = include_str!("../../configs/paper_mode1_a50.toml");

/// Relative change of K₀ between the calibration's elastic runs and the fit beyond which
/// `--calibrate` calibrates again at the fitted K₀ and fits again: for the laminate DCB-06
/// a K₀ of 2470 instead of 9490 N/mm³ moves the undamaged compliance by 11 %.
const CALIBRATION_K0_TOLERANCE: f64 = 0.10;

/// Most passes of a fit that calibrates again (`--calibrate`) or chooses its spacings again
/// (`--tolerance`) when the optimum moved away from what the pass assumed.
const FIT_PASSES: usize = 3;

/// Forward runs of one two-factor fit, for progress: 9 design points and about 40
/// refinement runs.
const RUNS_PER_FIT: usize = 9 + 40;

/// Names a `--factor` may use for a bilinear law's mode I parameters, beside the law's own
/// (`tau_i`, `k0_i`, `g_ic`): applied only when the law has no parameter of that name.
const FACTOR_ALIASES: [(&str, &str); 5] = [
    ("tau_cr", TAU_I),
    ("tau", TAU_I),
    ("k0", K0_I),
    ("gc", "g_ic"),
    ("g_c", "g_ic"),
];

/// The law's name for `name`: itself when the law has it, else the parameter its alias of
/// [`FACTOR_ALIASES`] stands for.
///
/// # Errors
/// [`InputError::Requirement`] naming `field` for a name the law does not have.
fn resolve_name(name: &str, names: &[&str], field: &'static str) -> Result<String, InputError> {
    let alias = FACTOR_ALIASES.iter().find(|(a, _)| *a == name).map(|(_, n)| *n);
    let resolved = match alias {
        Some(n) if !names.contains(&name) && names.contains(&n) => n.to_string(),
        _ => name.to_string(),
    };
    InputError::require(
        names.contains(&resolved.as_str()),
        field,
        "a parameter of the law (or tau_cr, k0, gc for tau_i, k0_i, g_ic)",
        format!("'{name}' (the law's parameters: {})", names.join(", ")),
    )?;
    Ok(resolved)
}

/// The region of `job` for a law with the parameters `names`, without the parameters
/// `fixed`: the `--factor`s, their names resolved against the law's ([`resolve_name`]), or
/// by default τ_cr (`tau_i`, linear) over `tau_range` and K₀ (`k0_i`, `k0_scale`) over
/// `k0_range`, less the fixed ones.
///
/// # Errors
/// [`InputError`] for a name the law does not have, a bad range, a factor that is also
/// fixed, no factor left or more than 5.
pub fn fit_region(job: &FitJob, names: &[&str], fixed: &[String]) -> Result<Region, InputError> {
    let factors = if job.factors.is_empty() {
        Region::new(job.tau_range.bounds(), job.k0_range.bounds())?
            .with_scale(K0_I, job.k0_scale)
            .factors
    } else {
        (job.factors.iter())
            .map(|f| {
                let name = resolve_name(&f.name, names, "--factor")?;
                InputError::require(
                    !fixed.contains(&name),
                    "--factor",
                    "a parameter that is not also fixed (--fix)",
                    &name,
                )?;
                let scale = f.scale_or_default(&name);
                Ok(Factor::new(&name, f.range.bounds(), scale))
            })
            .collect::<Result<Vec<_>, InputError>>()?
    };
    let free: Vec<Factor> = factors.into_iter().filter(|f| !fixed.contains(&f.name)).collect();
    InputError::require(
        !free.is_empty(),
        "--fix",
        "at least one parameter left to fit",
        format!("fixed: {}", fixed.join(", ")),
    )?;
    Region::from_factors(free)
}

/// Forward runs of one fit on a Table 2 distribution, for progress: an estimate, 9 design
/// points and about 60 refinement runs.
const RUNS_PER_DISTRIBUTION_FIT: usize = 9 + 60;

/// Runs each faer kernel of an identification job on one thread when the job's own loops
/// fan out (`par` is not [`Par::Seq`]), and restores faer's setting afterwards.
///
/// The policy of every identification entry point ([`fit`], [`sweep`], [`fit_distributions`],
/// [`super::fit_mode2`], [`super::bench_identification`]), for the whole job, model setup
/// included: the parallelism of an identification is over its design points (and over λ in
/// a sweep), with one forward run per thread, so that the cores are not oversubscribed by
/// nested pools and every identification's timings are measured the same way. With
/// `par = Par::Seq` faer keeps its own (rayon) setting.
///
/// faer's setting is global to the process: jobs run concurrently in one process share it.
pub fn with_identification_threads<T>(par: Par, job: impl FnOnce() -> T) -> T {
    struct Restore(faer::Par);
    impl Drop for Restore {
        fn drop(&mut self) {
            faer::set_global_parallelism(self.0);
        }
    }
    let _restore = Restore(faer::get_global_parallelism());
    if par != Par::Seq {
        faer::set_global_parallelism(faer::Par::Seq);
    }
    job()
}

/// The forward model of a mode I fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardKind {
    /// The condensed SSPH/MLPG DCB (the paper's model).
    Ssph,
    /// The Timoshenko beam on the cohesive foundation (fast, approximate).
    Beam,
}

/// The arguments of a mode I identification (those of `czm-fit --exp` and `czm-fit sweep`).
#[derive(Clone, Debug, PartialEq)]
pub struct FitJob {
    /// Experimental curve (`displacement_mm`, `load_N`, or as `format` maps it).
    pub exp: PathBuf,
    /// How `exp` is laid out (separator, column map with units); the default reads the
    /// fixed column names.
    pub format: RecordFormat,
    /// How `exp` is cleaned before it is fitted.
    pub cleaning: CleaningOptions,
    /// Weight λ of E_f in Eq. 5.2. Requirement: 0 ≤ λ ≤ 1 (a sweep takes its own list).
    pub lambda: f64,
    /// DCB case; None: the paper's §5.1 specimen (`configs/paper_mode1_a50.toml`, embedded).
    pub config: Option<PathBuf>,
    /// The forward model.
    pub model: ForwardKind,
    /// τ_cr range [MPa] (coded ±1 of the first design). Requirement: 0 < low < high.
    pub tau_range: ParamRange,
    /// K₀ range [N/mm³] (coded ±1 of the first design). Requirement: 0 < low < high.
    pub k0_range: ParamRange,
    /// How the K₀ range is coded (log by default: see [`Scale`]).
    pub k0_scale: Scale,
    /// The design factors (`--factor name=low,high`): when given, exactly these law
    /// parameters are fitted (2 to 5 of them) and the others keep the config's values;
    /// `tau_range`, `k0_range` and `k0_scale` are then not used. Empty: the paper's
    /// (τ_cr, K₀).
    pub factors: Vec<FactorSpec>,
    /// Factorial core of the design (resolution V: a half fraction only for 5 factors).
    pub core: Core,
    /// Budget of design runs (all sequential designs); None: three designs.
    pub max_runs: Option<usize>,
    /// Displacements n of Eq. 5.2. Requirement: n ≥ 10.
    pub n_points: usize,
    /// Centre replicates of the design (≥ 1; 0 is taken as 1).
    pub centre: usize,
    /// The central composite design.
    pub design: CcdKind,
    /// How the surface optimum is refined.
    pub refinement: Refinement,
    /// Law parameters fixed (`--fix`): set on the config's law and not fitted.
    pub fixed: Vec<FixedParameter>,
    /// Gaussian priors on ln θ of fitted parameters (`--prior`).
    pub priors: Vec<Prior>,
    /// Estimate the forward model's discretization error at the optimum (one run per record
    /// on the config's coarser level) and include it in the uncertainty.
    pub discretization_error: bool,
    /// A `czm-fit reduce` summary.json whose G_Ic replaces the config's.
    pub gic_from: Option<PathBuf>,
    /// Calibrate the specimen to the record's initial compliance before fitting
    /// ([`super::calibrate`]), with K₀ at the centre of `k0_range` (geometric mean); a fit
    /// ([`fit`]) whose K₀ lands more than 10 % from it calibrates again at the fitted K₀ and
    /// fits again, 3 passes at most; a sweep calibrates once.
    pub calibrate: Option<CalibrationTarget>,
    /// Run even when the record does not fit the specimen (`--skip-plausibility`): the
    /// check's errors become warnings.
    pub skip_plausibility: bool,
    /// Relative peak-load error to choose the spacings for (`--tolerance`), replacing the
    /// config's ([`DcbConfig::with_tolerance_spacing`] at the top of the τ_cr range, where
    /// the process zone is shortest); a fit whose optimum asks for finer spacings is run
    /// again on them.
    pub tolerance: Option<f64>,
    /// Where forward runs are cached (memory only by default; the command line's default
    /// is the persistent store, `--cache DIR`, `--no-cache`).
    pub cache: RunStoreChoice,
}

impl FitJob {
    /// The §5.1 fit of `exp` with `model`: λ = 0.5, τ_cr 8–16 MPa, K₀ 1500–4500 N/mm³,
    /// n = 100, a rotatable CCD with one centre point, the embedded specimen, the record
    /// read with the fixed column names and the default cleaning (the CLI's defaults).
    pub fn new(exp: PathBuf, model: ForwardKind) -> Self {
        Self {
            exp,
            format: RecordFormat::default(),
            cleaning: CleaningOptions::default(),
            lambda: 0.5,
            config: None,
            model,
            tau_range: ParamRange::new(8.0, 16.0),
            k0_range: ParamRange::new(1500.0, 4500.0),
            k0_scale: Scale::Log,
            factors: Vec::new(),
            core: Core::Auto,
            max_runs: None,
            n_points: 100,
            centre: 1,
            design: CcdKind::Rotatable,
            refinement: Refinement::GaussNewton,
            fixed: Vec::new(),
            priors: Vec::new(),
            discretization_error: true,
            gic_from: None,
            calibrate: None,
            skip_plausibility: false,
            tolerance: None,
            cache: RunStoreChoice::Memory,
        }
    }
}

/// One fit and what its files need.
#[derive(Clone, Debug)]
pub struct FitRun {
    /// The record fitted (cleaned).
    pub exp: TargetCurve,
    /// What the cleaning of the record removed and changed.
    pub record_cleaning: CleaningReceipt,
    /// The record against the specimen.
    pub plausibility: RecordCheck,
    /// Its name in figures: see [`record_label`].
    pub exp_label: String,
    /// The fit.
    pub result: FitResult,
    /// The curve at the refined optimum.
    pub fitted: Curve,
    /// The fitted curve against the record's noise.
    pub fit_quality: FitQuality,
    /// What the plausibility check and the fit quality warn about.
    pub warnings: Vec<String>,
    /// The inputs as `fit.json` records them (experiment, config, G_Ic, options, model).
    pub inputs: serde_json::Value,
    /// The calibration of `--calibrate`, if asked for.
    pub calibration: Option<Calibration>,
    /// The a-posteriori discretization check at the optimum.
    pub discretization_check: DiscretizationCheck,
}

/// A λ sweep and what its files need.
#[derive(Clone, Debug)]
pub struct SweepRun {
    /// The record fitted (cleaned).
    pub exp: TargetCurve,
    /// What the cleaning of the record removed and changed.
    pub record_cleaning: CleaningReceipt,
    /// The record against the specimen.
    pub plausibility: RecordCheck,
    /// Its name in figures.
    pub exp_label: String,
    /// One fit per λ, in the order given.
    pub results: Vec<FitResult>,
    /// The curve at each fit's refined optimum.
    pub curves: Vec<Curve>,
    /// Each fit's curve against the record's noise.
    pub fit_quality: Vec<FitQuality>,
    /// What the plausibility check and each fit's quality warn about, one list per fit.
    pub warnings: Vec<Vec<String>>,
    /// The a-posteriori discretization check at each fit's optimum.
    pub discretization_checks: Vec<DiscretizationCheck>,
    /// The inputs, as for [`FitRun::inputs`].
    pub inputs: serde_json::Value,
    /// The calibration of `--calibrate`, if asked for.
    pub calibration: Option<Calibration>,
    /// Forward runs computed for the whole sweep.
    pub forward_runs: usize,
    /// Requests answered from the memory cache.
    pub cache_hits: usize,
    /// Requests answered from the persistent run cache.
    pub cache_disk_hits: usize,
    /// Wall time of the fits [s].
    pub seconds: f64,
}

/// A particle distribution of Table 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// Its number in Table 2 (1, 2, 3).
    pub number: usize,
    /// Adherend spacing (dx, dy) [mm].
    pub adherend: [f64; 2],
    /// Cohesive-line spacing dxc [mm].
    pub cohesive: f64,
}

/// Table 2 of the paper: adherend (dx, dy) and cohesive dxc [mm].
pub const TABLE2: [Distribution; 3] = [
    Distribution {
        number: 1,
        adherend: [4.0, 2.0],
        cohesive: 0.1,
    },
    Distribution {
        number: 2,
        adherend: [2.0, 1.0],
        cohesive: 0.05,
    },
    Distribution {
        number: 3,
        adherend: [2.0, 1.0],
        cohesive: 0.01,
    },
];

/// A fit whose design had too few runs with values ([`WorkflowError::Design`]): what ran,
/// with each failed run's reason, and what `fit.json` records beside it.
#[derive(Clone, Debug)]
pub struct PartialFit {
    /// The design runs, the notes and the reason the fit stopped.
    pub failure: DesignFailure,
    /// What the cleaning of the record removed and changed.
    pub record_cleaning: CleaningReceipt,
    /// The inputs, as for [`FitRun::inputs`].
    pub inputs: serde_json::Value,
    /// The Table 2 distribution of a `sweep --distributions` fit.
    pub distribution: Option<usize>,
}

/// A fit ready to run.
struct Prepared {
    cfg: DcbConfig,
    exp: TargetCurve,
    record_cleaning: CleaningReceipt,
    plausibility: RecordCheck,
    exp_label: String,
    model: ModeIForward,
    opts: FitOptions,
    inputs: serde_json::Value,
    calibration: Option<Calibration>,
    /// K₀ of the calibration's elastic runs.
    calibration_k0: Option<f64>,
}

/// The config, record, model and options of `job`, with the spacings of `distribution`.
fn prepare(job: &FitJob, distribution: Option<Distribution>, pass: Pass) -> Result<Prepared, WorkflowError> {
    let Pass {
        calibration_k0,
        spacing_tau,
    } = pass;
    let mut cfg = match &job.config {
        Some(p) => read_dcb_config(p)?,
        None => toml::from_str::<DcbConfig>(DEFAULT_SPECIMEN).map_err(|e| IoError::Invalid {
            file: "embedded paper_mode1_a50".into(),
            message: e.to_string(),
        })?,
    };
    if let Some(p) = &job.gic_from {
        cfg.cohesive.g_ic_n_per_mm = gic_from_summary(p)?;
    }
    if let Some(d) = distribution {
        cfg.discretization.adherend = d.adherend;
        cfg.discretization.crack_path_dx = None;
        cfg.discretization.cohesive = d.cohesive;
    }
    let mut record = checked_record(
        &job.exp,
        &job.format,
        &job.cleaning,
        &cfg,
        "the mode I fit",
        job.skip_plausibility,
    )?;
    if job.calibrate.is_some() {
        record.check.answered_by_calibration();
    }
    let exp = TargetCurve::new(record.load_curve()).map_err(|error| WorkflowError::Experiment {
        file: job.exp.display().to_string(),
        error,
    })?;
    let mut cfg = cfg.covering(exp.range()[1]);
    if let Some(t) = job.tolerance {
        check_tolerance(t, "--tolerance")?;
        let mut at = cfg.clone();
        at.cohesive.tau_mpa = spacing_tau.unwrap_or(job.tau_range.bounds()[1]);
        cfg.discretization = at.with_tolerance_spacing(t).discretization;
    }
    let law_names: Vec<&str> = config_law(&cfg)?.0.parameter_names().to_vec();
    let fixed = apply_fixed(&mut cfg, &job.fixed, |n| resolve_name(n, &law_names, "--fix"))?;
    cfg.validate()?;
    let region = fit_region(job, &law_names, &fixed)?;
    let priors = (job.priors.iter())
        .map(|p| {
            Ok(Prior {
                name: resolve_name(&p.name, &law_names, "--prior")?,
                ..p.clone()
            })
        })
        .collect::<Result<Vec<_>, InputError>>()?;
    let calibration = match job.calibrate {
        None => None,
        Some(target) => {
            // K₀ at the geometric mean of its factor's range, the config's when not fitted
            let centre = (region.factors.iter())
                .find(|f| f.name == K0_I)
                .map(|f| (f.range[0] * f.range[1]).sqrt());
            let k0 = calibration_k0.or(centre).unwrap_or(cfg.cohesive.k0_n_per_mm3);
            let (calibrated, line, calibration) =
                calibrate_config(&cfg, job.model, &exp.points, CALIBRATION_WINDOW, target, k0)?;
            cfg = calibrated;
            Some((line, calibration, k0))
        }
    };
    let defaults = FitOptions::new(region);
    let opts = FitOptions {
        kind: job.design,
        core: job.core,
        n_points: job.n_points,
        centre: job.centre,
        max_design_runs: job.max_runs.unwrap_or(defaults.max_design_runs),
        refinement: job.refinement,
        priors,
        // the fan-out that `with_identification_threads(Par::default(), …)` is made for
        par: Par::default(),
        ..defaults
    };
    let mut model = forward_model(&cfg, job.model)?;
    if job.discretization_error {
        let factor = 1.0 / (COARSE_RATIO.powf(SQUARE_PEAK_ORDER) - 1.0);
        model = model.with_coarser(forward_model(&cfg.coarser_level(), job.model)?, factor);
    }
    let inputs = serde_json::json!({
        "experiment": job.exp.display().to_string(),
        "config": job.config.as_ref().map_or("embedded paper_mode1_a50".to_string(), |c| c.display().to_string()),
        "g_ic_n_per_mm": cfg.cohesive.g_ic_n_per_mm,
        "adherend_modulus_mpa": cfg.adherend.axial_modulus(),
        "discretization": cfg.discretization,
        "crack_length_mm": cfg.specimen.crack_length_mm,
        "calibration": calibration.as_ref().map(|(line, c, k0)| serde_json::json!({
            "initial_line": line, "calibration": c, "k0_n_per_mm3": k0
        })),
        "options": opts,
        "fixed": (fixed.iter().zip(&job.fixed))
            .map(|(n, f)| (n.clone(), f.value))
            .collect::<std::collections::BTreeMap<_, _>>(),
        "model": model.describe(),
    });
    Ok(Prepared {
        cfg,
        exp,
        record_cleaning: record.receipt,
        plausibility: record.check,
        exp_label: record_label(&job.exp)?,
        model,
        opts,
        inputs,
        calibration_k0: calibration.as_ref().map(|(_, _, k0)| *k0),
        calibration: calibration.map(|(_, c, _)| c),
    })
}

impl Prepared {
    /// The records of the fit, with their forward models.
    fn targets(&self) -> Vec<Target<'_>> {
        vec![Target {
            model: &self.model,
            exp: &self.exp,
        }]
    }

    /// The workflow error of a failed fit: a design failure keeps its runs, with the record's
    /// receipt and the inputs, for the outputs.
    fn failed(&self, e: FitError, distribution: Option<usize>) -> WorkflowError {
        match e {
            FitError::Design(failure) => WorkflowError::Design(Box::new(PartialFit {
                failure: *failure,
                record_cleaning: self.record_cleaning.clone(),
                inputs: self.inputs.clone(),
                distribution,
            })),
            e => InputError::from(e).into(),
        }
    }
}

/// The curve at a fit's refined optimum: the fit ran it already, so it comes from the cache.
fn optimum_curve(p: &Prepared, cache: &RunCache, r: &FitResult) -> Result<Curve, WorkflowError> {
    let run = cache.curve(&p.model, &r.refined.params);
    run.map(|c| (*c).clone()).map_err(WorkflowError::Optimum)
}

/// What a fit's optimum is checked for.
struct Assessment {
    quality: FitQuality,
    warnings: Vec<String>,
    discretization: DiscretizationCheck,
}

/// The quality of the fit `r` that gave `curve` ([`fit_quality`]), its a-posteriori
/// discretization check (the optimum on the coarser level) and the warnings of the fit:
/// the plausibility check's, the quality's, the large-opening bias of the linear arm at the
/// fitted curve's δ/a ([`crate::analysis::LargeOpening`]), then the discretization's.
fn assess(p: &Prepared, job: &FitJob, r: &FitResult, curve: &Curve) -> Result<Assessment, WorkflowError> {
    let fitted: Vec<(f64, f64)> = curve.points.iter().map(|q| (q.opening_mm, q.load_n)).collect();
    let quality = fit_quality(&p.exp.points, &fitted, true).map_err(|error| WorkflowError::Experiment {
        file: job.exp.display().to_string(),
        error,
    })?;
    let discretization = check_discretization(&p.cfg, curve, |coarse| {
        Ok(forward_model(coarse, job.model)?.simulate(&r.refined.params)?)
    });
    let mut warnings = p.plausibility.warnings.clone();
    warnings.extend(quality.warning.clone());
    warnings.extend(crate::analysis::LargeOpening::of(curve).warning);
    warnings.extend(discretization.warning.clone());
    Ok(Assessment {
        quality,
        warnings,
        discretization,
    })
}

/// What a fit pass changes in [`prepare`]: the K₀ of `--calibrate`'s elastic runs, and the
/// τ_cr that `--tolerance` chooses the spacings for.
#[derive(Clone, Copy, Debug, Default)]
struct Pass {
    calibration_k0: Option<f64>,
    spacing_tau: Option<f64>,
}

/// The next pass of a fit whose result `r` moved away from what `p` assumed: the
/// calibration's K₀ by more than 10 %, or the process zone beyond what spacings chosen
/// from the tolerance resolve. None when neither moved.
fn next_pass(p: &Prepared, r: &FitResult) -> Option<Pass> {
    let mut at_optimum = p.cfg.clone();
    for (name, value) in r.refined.params.pairs() {
        at_optimum.cohesive.set(name, value);
    }
    let (tau, k0) = (at_optimum.cohesive.tau_mpa, at_optimum.cohesive.k0_n_per_mm3);
    // K₀ not fitted: the calibration's is the config's, nothing moves
    let calibration_moved = p
        .calibration_k0
        .is_some_and(|assumed| (k0 / assumed - 1.0).abs() > CALIBRATION_K0_TOLERANCE);
    let spacing_moved = p.cfg.discretization.tolerance.is_some() && at_optimum.needs_finer_spacing();
    (calibration_moved || spacing_moved).then_some(Pass {
        calibration_k0: p.calibration_k0.map(|_| k0),
        spacing_tau: spacing_moved.then_some(tau),
    })
}

/// Fits (τ_cr, K₀) to `job.exp` at `job.lambda` (`czm-fit --exp FILE --lambda L`); one
/// progress stage, "forward runs". Follows [`with_identification_threads`].
///
/// # Errors
/// [`WorkflowError`]: a bad λ (before anything is built), an unreadable record or config, a
/// record that the cleaning refuses or that cannot be a target, a bad range or design, a
/// model that cannot be built.
///
/// # References
/// §5.1, Eqs. 5.1–5.2.
pub fn fit(job: &FitJob, progress: &dyn Progress) -> Result<FitRun, WorkflowError> {
    check_lambda(job.lambda)?;
    let store = job.cache.open()?;
    with_identification_threads(Par::default(), || {
        let (mut pass, mut count) = (Pass::default(), 1);
        let (p, result, cache) = loop {
            let p = prepare(job, None, pass)?;
            let cache = RunCache::with_store(store.clone());
            progress.stage("forward runs", RUNS_PER_FIT);
            let result = fit_at(&p.targets(), job.lambda, &p.opts, &cache, &|| progress.tick())
                .map_err(|e| p.failed(e, None))?;
            // the calibration assumed a K₀ and the spacings a τ_cr: when the fit lands far
            // from them, calibrate (the undamaged compliance depends on both) or choose the
            // spacings again at the optimum, and fit again
            match next_pass(&p, &result) {
                Some(next) if count < FIT_PASSES => (pass, count) = (next, count + 1),
                _ => break (p, result, cache),
            }
        };
        let fitted = optimum_curve(&p, &cache, &result)?;
        let Assessment {
            quality: fit_quality,
            warnings,
            discretization: discretization_check,
        } = assess(&p, job, &result, &fitted)?;
        Ok(FitRun {
            exp_label: p.exp_label,
            exp: p.exp,
            record_cleaning: p.record_cleaning,
            plausibility: p.plausibility,
            result,
            fitted,
            fit_quality,
            warnings,
            inputs: p.inputs,
            calibration: p.calibration,
            discretization_check,
        })
    })
}

/// Fits at every λ of `lambdas` with one cache of forward runs (`czm-fit sweep`, the
/// Table 3 analogue); `job.lambda` is not used. One progress stage. Follows
/// [`with_identification_threads`].
///
/// # Errors
/// As [`fit`], for every λ of `lambdas` (0 ≤ λ ≤ 1).
pub fn sweep(job: &FitJob, lambdas: &[f64], progress: &dyn Progress) -> Result<SweepRun, WorkflowError> {
    lambdas.iter().try_for_each(|&l| check_lambda(l))?;
    let store = job.cache.open()?;
    with_identification_threads(Par::default(), || {
        let p = prepare(job, None, Pass::default())?;
        let cache = RunCache::with_store(store);
        progress.stage("forward runs", lambdas.len() * RUNS_PER_FIT);
        let t0 = Instant::now();
        let results =
            sweep_at(&p.targets(), lambdas, &p.opts, &cache, &|| progress.tick()).map_err(|e| p.failed(e, None))?;
        let seconds = t0.elapsed().as_secs_f64();
        let curves = results
            .iter()
            .map(|r| optimum_curve(&p, &cache, r))
            .collect::<Result<Vec<_>, _>>()?;
        let assessments = (results.iter().zip(&curves))
            .map(|(r, c)| assess(&p, job, r, c))
            .collect::<Result<Vec<_>, _>>()?;
        let (mut fit_quality, mut warnings, mut discretization_checks) = (Vec::new(), Vec::new(), Vec::new());
        for a in assessments {
            fit_quality.push(a.quality);
            warnings.push(a.warnings);
            discretization_checks.push(a.discretization);
        }
        Ok(SweepRun {
            exp_label: p.exp_label,
            exp: p.exp,
            record_cleaning: p.record_cleaning,
            plausibility: p.plausibility,
            results,
            curves,
            fit_quality,
            warnings,
            discretization_checks,
            inputs: p.inputs,
            calibration: p.calibration,
            forward_runs: cache.forward_runs(),
            cache_hits: cache.hits(),
            cache_disk_hits: cache.disk_hits(),
            seconds,
        })
    })
}

/// The fit on one particle distribution of Table 2: a row of Table 4.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DistributionFit {
    /// The distribution's number in Table 2.
    pub number: usize,
    /// Adherend spacing (dx, dy) [mm].
    pub adherend: [f64; 2],
    /// Cohesive-line spacing dxc [mm].
    pub cohesive: f64,
    /// The fit.
    pub result: FitResult,
}

/// The fits of `czm-fit sweep --distributions` and what their files need.
#[derive(Clone, Debug)]
pub struct DistributionsRun {
    /// What the cleaning of the record removed and changed (one record for every fit).
    pub record_cleaning: CleaningReceipt,
    /// The inputs of the first fit, as for [`FitRun::inputs`] (the discretization differs
    /// per fit: each fit's model is in its result).
    pub inputs: serde_json::Value,
    /// One fit per distribution, in the order asked.
    pub fits: Vec<DistributionFit>,
}

/// Fits at `job.lambda` on each particle distribution of Table 2 named in `numbers` (1, 2,
/// 3; `czm-fit sweep --distributions`, the Table 4 analogue); one progress stage per
/// distribution. Follows [`with_identification_threads`].
///
/// # Errors
/// A number outside 1–3, and the errors of [`fit`].
pub fn fit_distributions(
    job: &FitJob,
    numbers: &[usize],
    progress: &dyn Progress,
) -> Result<DistributionsRun, WorkflowError> {
    check_lambda(job.lambda)?;
    let distributions = numbers
        .iter()
        .map(|&k| {
            TABLE2
                .iter()
                .find(|d| d.number == k)
                .copied()
                .ok_or_else(|| InputError::Requirement {
                    field: "distributions",
                    requirement: "1, 2 or 3 (Table 2)",
                    value: k.to_string(),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let store = job.cache.open()?;
    with_identification_threads(Par::default(), || {
        let mut run: Option<DistributionsRun> = None;
        for distribution in distributions {
            let p = prepare(job, Some(distribution), Pass::default())?;
            let cache = RunCache::with_store(store.clone());
            progress.stage(
                &format!("distribution {}", distribution.number),
                RUNS_PER_DISTRIBUTION_FIT,
            );
            let result = fit_at(&p.targets(), job.lambda, &p.opts, &cache, &|| progress.tick())
                .map_err(|e| p.failed(e, Some(distribution.number)))?;
            let fit = DistributionFit {
                number: distribution.number,
                adherend: distribution.adherend,
                cohesive: distribution.cohesive,
                result,
            };
            run.get_or_insert_with(|| DistributionsRun {
                record_cleaning: p.record_cleaning,
                inputs: p.inputs,
                fits: Vec::new(),
            })
            .fits
            .push(fit);
        }
        run.ok_or_else(|| {
            WorkflowError::from(InputError::Requirement {
                field: "distributions",
                requirement: "at least one of 1, 2, 3 (Table 2)",
                value: "none".into(),
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identification_threads_are_one_faer_thread_and_restored() {
        let before = faer::get_global_parallelism();
        let inside = with_identification_threads(Par::default(), faer::get_global_parallelism);
        #[cfg(feature = "rayon")]
        assert_eq!(inside, faer::Par::Seq);
        assert_eq!(faer::get_global_parallelism(), before);
        let serial = with_identification_threads(Par::Seq, faer::get_global_parallelism);
        assert_eq!(serial, before, "serial design points leave faer's setting alone");
    }

    /// `--factor` names resolve against the law's parameters (aliases only where the law
    /// lacks the name); unknown names or a bad range are refused by name; no factor is the
    /// paper's (τ_cr, K₀); a fixed parameter leaves the default factors, and may not be a
    /// `--factor` too; one factor is a region of one.
    #[test]
    fn factors_resolve_against_the_law() {
        let names = ["k0_i", "tau_i", "g_ic", "k0_ii", "tau_ii", "g_iic"];
        let spec = |t: &str| t.parse::<FactorSpec>().unwrap();
        let job = |f: &[&str]| FitJob {
            factors: f.iter().map(|t| spec(t)).collect(),
            ..FitJob::new("e.csv".into(), ForwardKind::Beam)
        };
        let r = fit_region(&job(&[]), &names, &[]).unwrap();
        assert_eq!(r.names(), ["tau_i", "k0_i"]);
        assert_eq!((r.factors[0].scale, r.factors[1].scale), (Scale::Linear, Scale::Log));
        let r = fit_region(&job(&["tau_cr=5,20", "k0=1000,10000", "gc=0.2,0.4"]), &names, &[]).unwrap();
        assert_eq!(r.names(), ["tau_i", "k0_i", "g_ic"]);
        assert_eq!(r.factors[2].range, [0.2, 0.4]);
        assert_eq!(r.factors[1].scale, Scale::Log);
        // a law with its own "k0" keeps it
        let r = fit_region(&job(&["k0=1,2", "tau1=3,4"]), &["tau1", "k0"], &[]).unwrap();
        assert_eq!(r.names(), ["k0", "tau1"]);
        let e = fit_region(&job(&["tau9=1,2", "k0_i=1,2"]), &names, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("'tau9'") && e.contains("k0_i, tau_i, g_ic"), "{e}");
        assert_eq!(fit_region(&job(&["tau_i=1,2"]), &names, &[]).unwrap().dim(), 1);
        let e = fit_region(&job(&["tau_i=2,1", "k0_i=1,2"]), &names, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("tau_i") && e.contains("0 < low < high"), "{e}");
        let fixed = ["k0_i".to_string()];
        assert_eq!(fit_region(&job(&[]), &names, &fixed).unwrap().names(), ["tau_i"]);
        let e = fit_region(&job(&["tau_i=1,2", "k0_i=1,2"]), &names, &fixed)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--factor") && e.contains("not also fixed"), "{e}");
        let both = ["k0_i".to_string(), "tau_i".to_string()];
        let e = fit_region(&job(&[]), &names, &both).unwrap_err().to_string();
        assert!(e.contains("at least one parameter left"), "{e}");
    }

    #[test]
    fn distribution_numbers_are_those_of_table2() {
        assert_eq!(TABLE2.map(|d| d.number), [1, 2, 3]);
        let job = FitJob::new("missing.csv".into(), ForwardKind::Beam);
        let e = fit_distributions(&job, &[4], &crate::workflow::Silent)
            .unwrap_err()
            .to_string();
        assert!(e.contains("distributions") && e.contains("got 4"), "{e}");
        let e = fit(&FitJob { lambda: -0.1, ..job }, &crate::workflow::Silent)
            .unwrap_err()
            .to_string();
        assert!(e.contains("0 ≤ λ ≤ 1") && e.contains("-0.1"), "{e}");
    }
}
