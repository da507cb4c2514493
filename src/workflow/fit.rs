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
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::calibrate::{calibrate_config, forward_model, with_coarser_level};
use super::discretization::{check_discretization, DiscretizationCheck};
use super::fixed::{apply_fixed, FixedParameter};
use super::plausibility::RecordCheck;
use super::record::{checked_record, CheckedRecord};
use super::{Progress, WorkflowError};
use crate::analysis::{Calibration, CalibrationTarget, InitialLine, CALIBRATION_WINDOW};
use crate::cohesive::CohesiveLaw;
use crate::doe::config_law;
use crate::doe::{
    check_lambda, check_lambdas, fit as fit_at, fit_quality, sweep as sweep_at, CcdKind, Core, Derivatives,
    DesignFailure, Factor, FitError, FitOptions, FitQuality, FitResult, ForwardModel, ModeIForward, Prior, Propagation,
    Refinement, Region, RunCache, RunStoreChoice, Scale, Target, TargetCurve, K0_I, TAU_I,
};
use crate::error::InputError;
use crate::io::{gic_from_summary, read_dcb_config, record_label, IoError, RecordFormat};
use crate::par::{map_indexed, Par};
use crate::reduction::{CleaningOptions, CleaningReceipt};
use crate::solver::Curve;
use crate::specimen::{check_tolerance, DcbConfig, LawFamily};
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
        format!(
            "'{name}' (the law's parameters: {}){}",
            names.join(", "),
            // the exponent exists once the config's law has a power-law bridging part
            if name == "bridge_exponent" {
                "; set cohesive.bridge_exponent in the config to give the trilinear law a power-law bridging part"
            } else {
                ""
            }
        ),
    )?;
    Ok(resolved)
}

/// The factors a fit of the trilinear law takes without `--factor`: the initiation G₁, the
/// bridging stress τ₂ and the bridging energy G₂, which shape the R-curve a record shows
/// (docs/composites.md); τ₁ and K₀ (and a bridging exponent) keep the config's values: a
/// record bounds τ₁ only with other records, and K₀ barely moves a laminate's curve.
const TRILINEAR_DEFAULT_FACTORS: [&str; 3] = ["g_tip", "tau_bridge", "g_bridge"];

/// Each default factor of [`TRILINEAR_DEFAULT_FACTORS`] ranges over the config's value
/// divided and multiplied by this, log-coded: the specimens of the measured laminate series
/// lie within it of their joint law (G₁ 0.32–0.38 against 0.36, τ₂ 0.63–0.92 against 0.67,
/// G₂ 0.49–0.67 against 0.59 N/mm, docs/composites.md), and the rotatable design's axial
/// points (× 1.98 and ÷ 1.98) keep the tip part softening (v_f1 = 2G₁/τ₁ > v₀) for laws like
/// theirs.
const TRILINEAR_DEFAULT_SPREAD: f64 = 1.5;

/// The τ_cr range \[MPa\] of the bilinear law's default fit (the paper's §5.1).
pub const DEFAULT_TAU_RANGE: [f64; 2] = [8.0, 16.0];

/// The K₀ range \[N/mm³\] of the bilinear law's default fit (the paper's §5.1).
pub const DEFAULT_K0_RANGE: [f64; 2] = [1500.0, 4500.0];

/// The factors of a fit without `--factor`: τ_cr over `tau_range` and K₀ over `k0_range`
/// (coded by `k0_scale`) for the bilinear law, [`TRILINEAR_DEFAULT_FACTORS`] over the law's
/// values ÷ and × [`TRILINEAR_DEFAULT_SPREAD`] (log) for the trilinear one.
///
/// # Errors
/// [`InputError`] for a bad range, the bilinear law's ranges given for a law without τ_cr
/// (they would not be used), or a law with neither set of parameters.
fn default_factors(job: &FitJob, law: &dyn CohesiveLaw) -> Result<Vec<Factor>, InputError> {
    let names = law.parameter_names();
    if names.contains(&TAU_I) {
        return Ok(Region::new(job.tau_bounds(), job.k0_bounds())?
            .with_scale(K0_I, job.k0_scale.unwrap_or(Scale::Log))
            .factors);
    }
    let given: Vec<&str> = [
        ("--tau-range", job.tau_range.is_some()),
        ("--k0-range", job.k0_range.is_some()),
        ("--k0-scale", job.k0_scale.is_some()),
    ]
    .into_iter()
    .filter_map(|(flag, given)| given.then_some(flag))
    .collect();
    InputError::require(
        given.is_empty(),
        "--tau-range, --k0-range, --k0-scale",
        "the bilinear law's default factors (τ_cr, K₀): for this law name the factors with --factor name=low,high",
        format!(
            "{} given, and the config's law has {}",
            given.join(", "),
            names.join(", ")
        ),
    )?;
    let values = law.parameters();
    let factors: Option<Vec<Factor>> = (TRILINEAR_DEFAULT_FACTORS.iter())
        .map(|&name| {
            let v = values[names.iter().position(|n| *n == name)?];
            let range = [v / TRILINEAR_DEFAULT_SPREAD, v * TRILINEAR_DEFAULT_SPREAD];
            Some(Factor::new(name, range, Scale::Log))
        })
        .collect();
    factors.ok_or_else(|| InputError::Requirement {
        field: "--factor",
        requirement: "the factors to fit, named for this law (--factor name=low,high)",
        value: format!("none given, and the law ({}) has no default factors", names.join(", ")),
    })
}

/// The region of `job` for `law` (its parameters, at the values of the config), without the
/// parameters `fixed`: the `--factor`s, their names resolved against the law's
/// (`resolve_name`), or by default τ_cr (`tau_i`, linear) over `tau_range` and K₀ (`k0_i`,
/// `k0_scale`) over `k0_range` for the bilinear law and [`TRILINEAR_DEFAULT_FACTORS`] around
/// the config's values for the trilinear one, less the fixed ones.
///
/// # Errors
/// [`InputError`] for a name the law does not have, a bad range, a factor that is also
/// fixed, no factor left or more than 5.
pub fn fit_region(job: &FitJob, law: &dyn CohesiveLaw, fixed: &[String]) -> Result<Region, InputError> {
    let names = law.parameter_names();
    let factors = if job.factors.is_empty() {
        default_factors(job, law)?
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ForwardKind {
    /// The condensed SSPH/MLPG DCB (the paper's model).
    #[default]
    Ssph,
    /// The Timoshenko beam on the cohesive foundation (fast, approximate).
    Beam,
}

/// The arguments of a mode I identification (those of `czm-fit --exp` and `czm-fit sweep`).
#[derive(Clone, Debug, PartialEq)]
pub struct FitJob {
    /// Experimental curve (`displacement_mm`, `load_N`, or as `format` maps it).
    pub exp: PathBuf,
    /// The other records of a joint fit: one parameter set fitted to all (Y the mean of the
    /// records' Y of Eq. 5.2, each record weighted equally; `doe::fit`). Empty: one record.
    pub joint: Vec<JointRecord>,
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
    /// τ_cr range \[MPa\] of the bilinear law's default fit (coded ±1 of the first design);
    /// None: [`DEFAULT_TAU_RANGE`]. Requirement: 0 < low < high, and a law with τ_cr (given
    /// for another law without `factors`, an error: it would not be used).
    pub tau_range: Option<ParamRange>,
    /// K₀ range \[N/mm³\] of the bilinear law's default fit; None: [`DEFAULT_K0_RANGE`].
    /// Requirement: as `tau_range`.
    pub k0_range: Option<ParamRange>,
    /// How the K₀ range is coded; None: log (see [`Scale`]). Requirement: as `tau_range`.
    pub k0_scale: Option<Scale>,
    /// The design factors (`--factor name=low,high`): when given, exactly these law
    /// parameters are fitted (2 to 5 of them) and the others keep the config's values;
    /// `tau_range`, `k0_range` and `k0_scale` are then not used. Empty: the paper's
    /// (τ_cr, K₀) for the bilinear law, (G₁, τ₂, G₂) around the config's values for the
    /// trilinear law ([`fit_region`]).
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
    /// Gauss–Newton refinements from distinct starts (`--starts`; 1: the surface optimum
    /// alone; more: a space-filling screen supplies the others, `doe::FitOptions::starts`).
    pub starts: usize,
    /// How the Gauss–Newton refinement differentiates (`--derivatives`).
    pub derivatives: Derivatives,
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
            joint: Vec::new(),
            format: RecordFormat::default(),
            cleaning: CleaningOptions::default(),
            lambda: crate::doe::DEFAULT_LAMBDA,
            config: None,
            model,
            tau_range: None,
            k0_range: None,
            k0_scale: None,
            factors: Vec::new(),
            core: Core::Auto,
            max_runs: None,
            n_points: 100,
            centre: 1,
            design: CcdKind::Rotatable,
            refinement: Refinement::GaussNewton,
            starts: 1,
            derivatives: Derivatives::Direct,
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

    /// The τ_cr range of the bilinear law's default fit: `tau_range`, else [`DEFAULT_TAU_RANGE`].
    pub fn tau_bounds(&self) -> [f64; 2] {
        self.tau_range.map_or(DEFAULT_TAU_RANGE, |r| r.bounds())
    }

    /// The K₀ range of the bilinear law's default fit: `k0_range`, else [`DEFAULT_K0_RANGE`].
    pub fn k0_bounds(&self) -> [f64; 2] {
        self.k0_range.map_or(DEFAULT_K0_RANGE, |r| r.bounds())
    }
}

/// A record of a joint fit beyond the first (`--exp` given again), with its config.
#[derive(Clone, Debug, PartialEq)]
pub struct JointRecord {
    /// The record.
    pub exp: PathBuf,
    /// Its DCB case; None: the first record's.
    pub config: Option<PathBuf>,
}

/// The requirement that `job` fits one record, for `what` (joint fits are single fits).
fn refuse_joint(job: &FitJob, what: &str) -> Result<(), InputError> {
    InputError::require(
        job.joint.is_empty(),
        "--exp",
        "one record for this command (a joint fit of several records is `czm-fit --exp A --exp B …`)",
        format!("{} records for {what}", 1 + job.joint.len()),
    )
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
    /// The other records of a joint fit (`job.joint`), in order; the fields above are the
    /// first record's.
    pub joint: Vec<RecordRun>,
    /// The whole law at the optimum.
    pub fitted_law: FittedLaw,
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
    /// Wall time of the fits \[s\].
    pub seconds: f64,
}

/// A particle distribution of Table 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// Its number in Table 2 (1, 2, 3).
    pub number: usize,
    /// Adherend spacing (dx, dy) \[mm\].
    pub adherend: [f64; 2],
    /// Cohesive-line spacing dxc \[mm\].
    pub cohesive: f64,
}

/// Table 2 of the paper: adherend (dx, dy) and cohesive dxc \[mm\].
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

/// One record of a fit ready to run: its config, the record, its forward model.
struct PreparedRecord {
    /// The record's file.
    path: PathBuf,
    cfg: DcbConfig,
    exp: TargetCurve,
    record_cleaning: CleaningReceipt,
    plausibility: RecordCheck,
    exp_label: String,
    model: ModeIForward,
    /// `--calibrate`'s line, calibration and the K₀ of its elastic runs.
    calibration: Option<(InitialLine, Calibration, f64)>,
    /// The cleaned record's initial window (the steepest toe line's), if any.
    initial_window: Option<[f64; 2]>,
}

/// A fit ready to run: its records (the first, then the others of a joint fit), the options
/// and what `fit.json` records as its inputs.
struct Prepared {
    records: Vec<PreparedRecord>,
    opts: FitOptions,
    inputs: serde_json::Value,
}

/// The config of record `config` (the embedded §5.1 specimen when None), the record at
/// `exp_path` checked against it and its target curve, the config covering the record
/// with the job's G_Ic source, the `distribution`'s spacings and the tolerance's spacings
/// at `spacing_tau` applied.
fn load_record(
    job: &FitJob,
    exp_path: &Path,
    config: Option<&Path>,
    distribution: Option<Distribution>,
    spacing_tau: Option<f64>,
) -> Result<(DcbConfig, CheckedRecord, TargetCurve), WorkflowError> {
    let mut cfg = match config {
        Some(p) => read_dcb_config(p)?,
        None => toml::from_str::<DcbConfig>(DEFAULT_SPECIMEN).map_err(|e| IoError::Invalid {
            file: "embedded paper_mode1_a50".into(),
            message: e.to_string(),
        })?,
    };
    if let Some(p) = &job.gic_from {
        // two sources of one value: the fixed one would win without a word
        let fixed = (job.fixed.iter()).find(|f| resolve_name(&f.name, &["g_ic", "g_tip"], "--fix").is_ok());
        InputError::require(
            fixed.is_none(),
            "--gic-from",
            "G_Ic from one source: the reduce summary, or --fix g_ic=VALUE",
            format!(
                "both --gic-from {} and --fix {}",
                p.display(),
                fixed.map_or("", |f| f.name.as_str())
            ),
        )?;
        cfg.cohesive.g_ic_n_per_mm = gic_from_summary(p)?;
    }
    if let Some(d) = distribution {
        cfg.discretization.adherend = d.adherend;
        cfg.discretization.crack_path_dx = None;
        cfg.discretization.cohesive = d.cohesive;
    }
    let mut record = checked_record(
        exp_path,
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
        file: exp_path.display().to_string(),
        error,
    })?;
    let mut cfg = cfg.covering(exp.range()[1]);
    if let Some(t) = job.tolerance {
        check_tolerance(t, "--tolerance")?;
        let mut at = cfg.clone();
        at.cohesive.tau_mpa = match spacing_tau {
            Some(tau) => tau,
            None => strongest_tip(job, &cfg)?,
        };
        cfg.discretization = at.with_tolerance_spacing(t).discretization;
    }
    Ok((cfg, record, exp))
}

/// The tip strength (τ_cr of the bilinear law, τ₁ of the trilinear one) whose process zone,
/// the shortest of the fit's, the first pass's spacings of `--tolerance` are chosen for: the
/// top of its range where it is a factor, the config's where it is not.
///
/// # Errors
/// [`WorkflowError`] for a config without a law or a factor the law does not have.
fn strongest_tip(job: &FitJob, cfg: &DcbConfig) -> Result<f64, WorkflowError> {
    let (law, _) = config_law(cfg)?;
    let region = fit_region(job, law.as_ref(), &[])?;
    let tip = (region.factors.iter()).find(|f| [TAU_I, "tau_tip"].contains(&f.name.as_str()));
    Ok(tip.map_or(cfg.cohesive.tau_mpa, |f| f.range[1]))
}

/// The (record, config) pairs of `job`: the first record with `job.config`, then those of
/// `job.joint`, each with its own config or the first's.
fn record_sources(job: &FitJob) -> Vec<(&Path, Option<&Path>)> {
    std::iter::once((job.exp.as_path(), job.config.as_deref()))
        .chain((job.joint.iter()).map(|r| (r.exp.as_path(), r.config.as_deref().or(job.config.as_deref()))))
        .collect()
}

/// The requirement that no record of a joint fit is given twice (the same file by any path):
/// each record counts as a specimen of its own, and a copy would narrow the intervals with
/// no new information.
fn refuse_repeated_records(sources: &[(&Path, Option<&Path>)]) -> Result<(), InputError> {
    let records: Vec<&Path> = sources.iter().map(|&(exp, _)| exp).collect();
    match super::repeated_file(&records) {
        None => Ok(()),
        Some((first, again)) => Err(InputError::Requirement {
            field: "--exp",
            requirement: "each record once (a joint fit counts every record as a specimen)",
            value: format!("{} is {} again", records[again].display(), records[first].display()),
        }),
    }
}

/// The requirement that the records of a joint fit share the law's parameters that are not
/// fitted (one law for all the specimens; a G_c that differs between the configs would be
/// fitted as the first record's).
fn check_joint_law(first: &DcbConfig, other: &DcbConfig, path: &Path, region: &Region) -> Result<(), WorkflowError> {
    let ((law, _), (other_law, _)) = (config_law(first)?, config_law(other)?);
    let fitted = |name: &str| region.factors.iter().any(|f| f.name == name);
    let (values, others) = (law.parameters(), other_law.parameters());
    let differing = (law.parameter_names().iter())
        .zip(values.iter().zip(&others))
        .find(|(name, (a, b))| !fitted(name) && (*a - *b).abs() > 1e-9 * a.abs().max(b.abs()));
    match differing {
        None => Ok(()),
        Some((name, (a, b))) => Err(InputError::Requirement {
            field: "--exp",
            requirement: "joint records whose configs give the law's parameters that are not fitted one value \
                          (fit the parameter as a --factor, or give every config the same value)",
            value: format!(
                "{name} {b} in the config of {} against {a} in the first record's",
                path.display()
            ),
        }
        .into()),
    }
}

/// The requirement that every record of a joint fit is of the first record's kind: the
/// same mode mixity R and the same law family.
fn check_joint(first: &DcbConfig, other: &DcbConfig, path: &Path) -> Result<(), InputError> {
    InputError::require(
        other.specimen.ratio_r == first.specimen.ratio_r,
        "--exp",
        "joint records of one mode (the same mode ratio R in every config)",
        format!(
            "{}: R = {} against the first record's R = {}",
            path.display(),
            other.specimen.ratio_r,
            first.specimen.ratio_r
        ),
    )?;
    InputError::require(
        other.cohesive.law == first.cohesive.law,
        "--exp",
        "joint records of one law family (the same [cohesive] law in every config)",
        format!(
            "{}: {:?} against {:?}",
            path.display(),
            other.cohesive.law,
            first.cohesive.law
        ),
    )
}

/// The configs, records, models and options of `job`, with the spacings of `distribution`.
fn prepare(job: &FitJob, distribution: Option<Distribution>, pass: Pass) -> Result<Prepared, WorkflowError> {
    let Pass {
        calibration_k0,
        spacing_tau,
    } = pass;
    let sources = record_sources(job);
    refuse_repeated_records(&sources)?;
    let mut loaded = sources
        .iter()
        .map(|&(exp, config)| load_record(job, exp, config, distribution, spacing_tau))
        .collect::<Result<Vec<_>, _>>()?;
    let (law, _) = config_law(&loaded[0].0)?;
    let law_names = law.parameter_names();
    let mut fixed = Vec::new();
    for (cfg, _, _) in &mut loaded {
        fixed = apply_fixed(cfg, &job.fixed, |n| resolve_name(n, law_names, "--fix"))?;
        cfg.validate()?;
    }
    for ((cfg, _, _), (path, _)) in loaded.iter().zip(&sources).skip(1) {
        check_joint(&loaded[0].0, cfg, path)?;
    }
    let region = fit_region(job, law.as_ref(), &fixed)?;
    for ((cfg, _, _), (path, _)) in loaded.iter().zip(&sources).skip(1) {
        check_joint_law(&loaded[0].0, cfg, path, &region)?;
    }
    let priors = (job.priors.iter())
        .map(|p| {
            Ok(Prior {
                name: resolve_name(&p.name, law_names, "--prior")?,
                ..p.clone()
            })
        })
        .collect::<Result<Vec<_>, InputError>>()?;
    let defaults = FitOptions::new(region);
    let opts = FitOptions {
        kind: job.design,
        core: job.core,
        n_points: job.n_points,
        centre: job.centre,
        max_design_runs: job.max_runs.unwrap_or(defaults.max_design_runs),
        refinement: job.refinement,
        starts: job.starts,
        derivatives: job.derivatives,
        priors,
        // the fan-out that `with_identification_threads(Par::default(), …)` is made for
        par: Par::default(),
        ..defaults
    };
    let records = (loaded.into_iter().zip(&sources))
        .map(|((mut cfg, record, exp), (path, _))| {
            let calibration = match job.calibrate {
                None => None,
                Some(target) => {
                    // K₀ at the geometric mean of its factor's range, the config's when not fitted
                    let centre = (opts.region.factors.iter())
                        .find(|f| f.name == K0_I)
                        .map(|f| (f.range[0] * f.range[1]).sqrt());
                    let k0 = calibration_k0.or(centre).unwrap_or(cfg.cohesive.k0_n_per_mm3);
                    let window = record.records.initial_window.unwrap_or(CALIBRATION_WINDOW);
                    let (calibrated, line, calibration) =
                        calibrate_config(&cfg, job.model, &exp.points, window, target, k0)?;
                    cfg = calibrated;
                    Some((line, calibration, k0))
                }
            };
            let mut model = forward_model(&cfg, job.model)?;
            if job.discretization_error {
                model = with_coarser_level(model, &cfg, job.model);
            }
            Ok(PreparedRecord {
                path: path.to_path_buf(),
                exp_label: record_label(path)?,
                cfg,
                exp,
                record_cleaning: record.receipt,
                plausibility: record.check,
                model,
                calibration,
                initial_window: record.records.initial_window,
            })
        })
        .collect::<Result<Vec<_>, WorkflowError>>()?;
    let describe = |r: &PreparedRecord, config: Option<&Path>| {
        serde_json::json!({
            "experiment": r.path.display().to_string(),
            "config": config.map_or("embedded paper_mode1_a50".to_string(), |c| c.display().to_string()),
            "g_ic_n_per_mm": r.cfg.cohesive.g_ic_n_per_mm,
            "adherend_modulus_mpa": r.cfg.adherend.axial_modulus(),
            "discretization": r.cfg.discretization,
            "crack_length_mm": r.cfg.specimen.crack_length_mm,
            "calibration": r.calibration.as_ref().map(|(line, c, k0)| serde_json::json!({
                "initial_line": line, "calibration": c, "k0_n_per_mm3": k0
            })),
            "model": r.model.describe(),
        })
    };
    let mut inputs = describe(&records[0], sources[0].1);
    inputs["options"] = serde_json::json!(opts);
    inputs["fixed"] = serde_json::json!((fixed.iter().zip(&job.fixed))
        .map(|(n, f)| (n.clone(), f.value))
        .collect::<std::collections::BTreeMap<_, _>>());
    if records.len() > 1 {
        inputs["joint_records"] = serde_json::json!((records.iter().zip(&sources))
            .map(|(r, (_, c))| describe(r, *c))
            .collect::<Vec<_>>());
    }
    Ok(Prepared { records, opts, inputs })
}

impl Prepared {
    /// The records of the fit, with their forward models.
    fn targets(&self) -> Vec<Target<'_>> {
        (self.records.iter())
            .map(|r| Target {
                model: &r.model,
                exp: &r.exp,
            })
            .collect()
    }

    /// The first record (the only one but for a joint fit).
    fn first(&self) -> &PreparedRecord {
        &self.records[0]
    }

    /// The workflow error of a failed fit: a design failure keeps its runs, with the record's
    /// receipt and the inputs, for the outputs.
    fn failed(&self, e: FitError, distribution: Option<usize>) -> WorkflowError {
        match e {
            FitError::Design(failure) => WorkflowError::Design(Box::new(PartialFit {
                failure: *failure,
                record_cleaning: self.first().record_cleaning.clone(),
                inputs: self.inputs.clone(),
                distribution,
            })),
            e => InputError::from(e).into(),
        }
    }
}

/// The curve of `record` at a fit's refined optimum: the fit ran it already, so it comes
/// from the cache.
fn optimum_curve(record: &PreparedRecord, cache: &RunCache, r: &FitResult) -> Result<Curve, WorkflowError> {
    let run = cache.curve(&record.model, &r.refined.params);
    run.map(|c| (*c).clone()).map_err(WorkflowError::Optimum)
}

/// What a fit's optimum is checked for.
struct Assessment {
    quality: FitQuality,
    warnings: Vec<String>,
    discretization: DiscretizationCheck,
}

/// The quality of the fit `r` on `record`, whose curve is `curve` ([`fit_quality`]), its
/// a-posteriori discretization check (the optimum on the coarser level) and the warnings of
/// the fit: the plausibility check's, the quality's, the large-opening bias of the linear
/// arm at the fitted curve's δ/a ([`crate::analysis::LargeOpening`]), then the
/// discretization's.
fn assess(
    record: &PreparedRecord,
    job: &FitJob,
    cache: &RunCache,
    r: &FitResult,
    curve: &Curve,
) -> Result<Assessment, WorkflowError> {
    let fitted: Vec<(f64, f64)> = curve.points.iter().map(|q| (q.opening_mm, q.load_n)).collect();
    let propagation = match record.cfg.cohesive.law {
        LawFamily::Trilinear => Propagation::Bridging,
        LawFamily::Bilinear => Propagation::OneToughness,
    };
    let quality = fit_quality(&record.exp.points, &fitted, propagation, record.initial_window).map_err(|error| {
        WorkflowError::Experiment {
            file: record.path.display().to_string(),
            error,
        }
    })?;
    // the model's coarser level is that of the check: the uncertainty's Richardson term ran
    // it at the optimum already (cached)
    let discretization = check_discretization(&record.cfg, curve, |coarse| match record.model.coarser() {
        Some((model, _)) => cache.curve(model, &r.refined.params).map_err(|e| e.to_string()),
        None => (forward_model(coarse, job.model).map_err(|e| e.to_string()))
            .and_then(|m| m.simulate(&r.refined.params).map_err(|e| e.to_string()))
            .map(Arc::new),
    });
    let mut warnings = record.plausibility.warnings.clone();
    warnings.extend(quality.warning.clone());
    warnings.extend(crate::analysis::LargeOpening::of(curve, !record.cfg.kinematics.is_linear()).warning);
    warnings.extend(discretization.warning.clone());
    warnings.extend(super::plausibility::mode_ii_default_warning(&record.cfg));
    // the note that says so, among the warnings that a reader of fit.json looks at
    warnings.extend(r.notes.iter().filter(|n| n.starts_with("EXTRAPOLATION")).cloned());
    Ok(Assessment {
        quality,
        warnings,
        discretization,
    })
}

/// The whole law at a fit's optimum (`fitted_law` of `fit.json`): the fitted parameters
/// and every other one from the first record's config, so that `simulate --params` applies
/// the law that was fitted whatever config it runs.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FittedLaw {
    /// The law family (`bilinear`, `trilinear`).
    pub law: String,
    /// Every parameter of the law by name.
    pub parameters: crate::doe::ParamVector,
}

impl FittedLaw {
    /// The law of `cfg` with the parameters of `r`'s refined optimum.
    fn of(cfg: &DcbConfig, r: &FitResult) -> Result<Self, InputError> {
        let mut at = cfg.clone();
        for (name, value) in r.refined.params.pairs() {
            at.cohesive.set(name, value);
        }
        let (law, values) = config_law(&at)?;
        let names: Vec<String> = law.parameter_names().iter().map(|n| n.to_string()).collect();
        Ok(Self {
            law: law.name().to_string(),
            parameters: crate::doe::ParamVector::new(&names, &values),
        })
    }
}

/// The run of one record of a joint fit beyond the first, with what its files need.
#[derive(Clone, Debug)]
pub struct RecordRun {
    /// The record fitted (cleaned).
    pub exp: TargetCurve,
    /// Its name in figures.
    pub exp_label: String,
    /// What the cleaning of the record removed and changed.
    pub record_cleaning: CleaningReceipt,
    /// The record against its specimen.
    pub plausibility: RecordCheck,
    /// The curve of its specimen at the joint optimum.
    pub fitted: Curve,
    /// The fitted curve against the record's noise.
    pub fit_quality: FitQuality,
    /// What the plausibility check and the fit quality warn about.
    pub warnings: Vec<String>,
    /// The a-posteriori discretization check at the optimum.
    pub discretization_check: DiscretizationCheck,
    /// The calibration of `--calibrate`, if asked for.
    pub calibration: Option<Calibration>,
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
    let first = p.first();
    let mut at_optimum = first.cfg.clone();
    for (name, value) in r.refined.params.pairs() {
        at_optimum.cohesive.set(name, value);
    }
    let (tau, k0) = (at_optimum.cohesive.tau_mpa, at_optimum.cohesive.k0_n_per_mm3);
    // K₀ not fitted: the calibration's is the config's, nothing moves
    let calibration_k0 = first.calibration.as_ref().map(|c| c.2);
    let calibration_moved = calibration_k0.is_some_and(|assumed| (k0 / assumed - 1.0).abs() > CALIBRATION_K0_TOLERANCE);
    let spacing_moved = (p.records.iter()).any(|rec| {
        rec.cfg.discretization.tolerance.is_some() && {
            let mut c = rec.cfg.clone();
            r.refined.params.pairs().for_each(|(n, v)| {
                c.cohesive.set(n, v);
            });
            c.needs_finer_spacing()
        }
    });
    (calibration_moved || spacing_moved).then_some(Pass {
        calibration_k0: calibration_k0.map(|_| k0),
        spacing_tau: spacing_moved.then_some(tau),
    })
}

/// The warning of a fit whose last pass `p` still asked for the `next`: after [`FIT_PASSES`]
/// passes the calibration's K₀ or the spacings do not settle at the optimum.
fn unsettled_pass(p: &Prepared, next: Pass) -> String {
    let assumed = p.first().calibration.as_ref().map(|c| c.2);
    match (assumed, next.calibration_k0) {
        (Some(assumed), Some(k0)) if (k0 / assumed - 1.0).abs() > CALIBRATION_K0_TOLERANCE => format!(
            "--calibrate did not settle in {FIT_PASSES} passes: the fitted K₀ {k0:.0} N/mm³ is {:+.0} % from the \
             {assumed:.0} N/mm³ of the last calibration; the modulus and K₀ both set the initial compliance and trade \
             off, so the calibrated modulus and the fitted K₀ are not determined apart: fix K₀ (--fix k0_i=VALUE, e.g. \
             the adhesive's G_a/t) or fit without --calibrate",
            100.0 * (k0 / assumed - 1.0)
        ),
        _ => format!(
            "--tolerance did not settle in {FIT_PASSES} passes: the optimum still asks for finer spacings than the \
             last pass's (its error estimate may exceed the tolerance)"
        ),
    }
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
        let (p, result, cache, unsettled) = loop {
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
                next => {
                    let unsettled = next.map(|next| unsettled_pass(&p, next));
                    break (p, result, cache, unsettled);
                }
            }
        };
        let mut runs = (p.records.iter())
            .map(|rec| {
                let fitted = optimum_curve(rec, &cache, &result)?;
                let a = assess(rec, job, &cache, &result, &fitted)?;
                Ok((fitted, a))
            })
            .collect::<Result<Vec<_>, WorkflowError>>()?
            .into_iter();
        let (fitted, first) = runs.next().ok_or_else(|| InputError::Requirement {
            field: "--exp",
            requirement: "at least one record",
            value: "none".into(),
        })?;
        let fitted_law = FittedLaw::of(&p.first().cfg, &result)?;
        let labels: Vec<String> = p.records.iter().map(|r| r.exp_label.clone()).collect();
        let joint_fit = labels.len() > 1;
        let disagreement = disagreement_warning(&result, &labels);
        let mut records = p.records.into_iter();
        let main = records.next().ok_or_else(|| InputError::Requirement {
            field: "--exp",
            requirement: "at least one record",
            value: "none".into(),
        })?;
        let joint = (records.zip(runs))
            .map(|(rec, (fitted, a))| RecordRun {
                exp: rec.exp,
                exp_label: rec.exp_label,
                record_cleaning: rec.record_cleaning,
                plausibility: rec.plausibility,
                fitted,
                fit_quality: a.quality,
                warnings: a.warnings,
                discretization_check: a.discretization,
                calibration: rec.calibration.map(|c| c.1),
            })
            .collect();
        Ok(FitRun {
            exp_label: main.exp_label,
            exp: main.exp,
            record_cleaning: main.record_cleaning,
            plausibility: main.plausibility,
            result,
            fitted,
            fit_quality: first.quality,
            // a joint fit's first record's own warnings name it, as the other records' do
            warnings: (first.warnings.into_iter())
                .map(|w| if joint_fit { format!("{}: {w}", labels[0]) } else { w })
                .chain(unsettled)
                .chain(disagreement)
                .collect(),
            inputs: p.inputs,
            calibration: main.calibration.map(|c| c.1),
            discretization_check: first.discretization,
            joint,
            fitted_law,
        })
    })
}

/// The warning of a joint fit whose records do not share one law
/// ([`crate::doe::RecordAgreement`]), each record's own estimate named by its `labels`.
fn disagreement_warning(result: &FitResult, labels: &[String]) -> Option<String> {
    let agreement = result.uncertainty.as_ref()?.basis.record_agreement.as_ref()?;
    if !agreement.disagree() {
        return None;
    }
    let own: Vec<String> = (agreement.per_record.iter().zip(labels))
        .map(|(estimate, label)| {
            let values: Vec<String> = (estimate.iter())
                .map(|(name, value)| {
                    let (symbol, unit) = crate::doe::symbol_and_unit(name);
                    format!("{symbol} {} {unit}", crate::doe::significant(*value))
                })
                .collect();
            format!("{label}: {}", values.join(", ").trim_end())
        })
        .collect();
    Some(format!(
        "the records do not share one law: their own estimates (linearized at the joint centre) differ \
         beyond their noise (Q = {:.1} > {:.1}, the 0.99 quantile of χ² with {} degrees of freedom): {}; \
         the joint estimate and its intervals describe none of them. Fit them apart, or check what differs \
         between them (material, modulus, G_c, a₀, width)",
        agreement.statistic,
        agreement.threshold_99,
        agreement.degrees_of_freedom,
        own.join("; ")
    ))
}

/// Fits at every λ of `lambdas` with one cache of forward runs (`czm-fit sweep`, the
/// Table 3 analogue); `job.lambda` is not used. One progress stage. Follows
/// [`with_identification_threads`].
///
/// # Errors
/// As [`fit`], for every λ of `lambdas` (0 ≤ λ ≤ 1).
pub fn sweep(job: &FitJob, lambdas: &[f64], progress: &dyn Progress) -> Result<SweepRun, WorkflowError> {
    check_lambdas(lambdas)?;
    let store = job.cache.open()?;
    refuse_joint(job, "a λ sweep")?;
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
            .map(|r| optimum_curve(p.first(), &cache, r))
            .collect::<Result<Vec<_>, _>>()?;
        // each check's coarser run (cached only at the uncertainty's estimate) in parallel
        let assessments = map_indexed(results.len(), Par::default(), |k| {
            assess(p.first(), job, &cache, &results[k], &curves[k])
        })
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
        let (mut fit_quality, mut warnings, mut discretization_checks) = (Vec::new(), Vec::new(), Vec::new());
        for a in assessments {
            fit_quality.push(a.quality);
            warnings.push(a.warnings);
            discretization_checks.push(a.discretization);
        }
        let first = p.records.into_iter().next().ok_or_else(|| InputError::Requirement {
            field: "--exp",
            requirement: "a record",
            value: "none".into(),
        })?;
        Ok(SweepRun {
            exp_label: first.exp_label,
            exp: first.exp,
            record_cleaning: first.record_cleaning,
            plausibility: first.plausibility,
            results,
            curves,
            fit_quality,
            warnings,
            discretization_checks,
            inputs: p.inputs,
            calibration: first.calibration.map(|c| c.1),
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
    /// Adherend spacing (dx, dy) \[mm\].
    pub adherend: [f64; 2],
    /// Cohesive-line spacing dxc \[mm\].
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
    InputError::require(
        job.model == ForwardKind::Ssph,
        "--distributions",
        "the SSPH model (they are its particle distributions of Table 2; the beam model has none)",
        "--model beam",
    )?;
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
    refuse_joint(job, "a fit per Table 2 distribution")?;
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
                record_cleaning: p.first().record_cleaning.clone(),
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
    use crate::cohesive::{BilinearLaw, CohesiveParams, TrilinearLaw, TrilinearParams};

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

    /// The bilinear and trilinear laws of the region tests: the paper's §5.1 law and the
    /// joint law of the Hartlen configs (optionally with a power-law bridging part).
    fn bilinear() -> BilinearLaw {
        BilinearLaw::new(CohesiveParams::isotropic(2500.0, 12.0, 0.3)).unwrap()
    }

    fn trilinear(bridge_exponent: Option<f64>) -> TrilinearLaw {
        TrilinearLaw::new(TrilinearParams {
            k0: 1e4,
            tau_tip: 35.0,
            g_tip: 0.3564,
            tau_bridge: 0.6661,
            g_bridge: 0.5934,
            bridge_exponent,
        })
        .unwrap()
    }

    /// `--factor` names resolve against the law's parameters (aliases only where the law
    /// lacks the name); unknown names or a bad range are refused by name; no factor is the
    /// paper's (τ_cr, K₀); a fixed parameter leaves the default factors, and may not be a
    /// `--factor` too; one factor is a region of one.
    #[test]
    fn factors_resolve_against_the_law() {
        let spec = |t: &str| t.parse::<FactorSpec>().unwrap();
        let job = |f: &[&str]| FitJob {
            factors: f.iter().map(|t| spec(t)).collect(),
            ..FitJob::new("e.csv".into(), ForwardKind::Beam)
        };
        let law = bilinear();
        let r = fit_region(&job(&[]), &law, &[]).unwrap();
        assert_eq!(r.names(), ["tau_i", "k0_i"]);
        assert_eq!((r.factors[0].scale, r.factors[1].scale), (Scale::Linear, Scale::Log));
        let r = fit_region(&job(&["tau_cr=5,20", "k0=1000,10000", "gc=0.2,0.4"]), &law, &[]).unwrap();
        assert_eq!(r.names(), ["tau_i", "k0_i", "g_ic"]);
        assert_eq!(r.factors[2].range, [0.2, 0.4]);
        assert_eq!(r.factors[1].scale, Scale::Log);
        // a law with its own "k0" keeps it
        let r = fit_region(&job(&["k0=1,2", "tau_tip=3,4"]), &trilinear(None), &[]).unwrap();
        assert_eq!(r.names(), ["k0", "tau_tip"]);
        let e = fit_region(&job(&["tau9=1,2", "k0_i=1,2"]), &law, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("'tau9'") && e.contains("k0_i, tau_i, g_ic"), "{e}");
        // the exponent of a linear bridging part: the config is what lacks it
        let e = fit_region(&job(&["bridge_exponent=1,5"]), &trilinear(None), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("set cohesive.bridge_exponent in the config"), "{e}");
        assert_eq!(
            fit_region(&job(&["bridge_exponent=1,5"]), &trilinear(Some(4.0)), &[])
                .unwrap()
                .names(),
            ["bridge_exponent"]
        );
        assert_eq!(fit_region(&job(&["tau_i=1,2"]), &law, &[]).unwrap().dim(), 1);
        let e = fit_region(&job(&["tau_i=2,1", "k0_i=1,2"]), &law, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("tau_i") && e.contains("0 < low < high"), "{e}");
        let fixed = ["k0_i".to_string()];
        assert_eq!(fit_region(&job(&[]), &law, &fixed).unwrap().names(), ["tau_i"]);
        let e = fit_region(&job(&["tau_i=1,2", "k0_i=1,2"]), &law, &fixed)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--factor") && e.contains("not also fixed"), "{e}");
        let both = ["k0_i".to_string(), "tau_i".to_string()];
        let e = fit_region(&job(&[]), &law, &both).unwrap_err().to_string();
        assert!(e.contains("at least one parameter left"), "{e}");
    }

    /// Without `--factor` a trilinear law fits G₁, τ₂ and G₂, log-coded over the config's
    /// values ÷ and × 1.5 (with or without a bridging exponent, which stays fixed), less the
    /// fixed ones; the rotatable design's axial points keep the Hartlen law's tip part
    /// softening.
    #[test]
    fn a_trilinear_law_has_default_factors_around_the_configs_law() {
        let job = FitJob::new("e.csv".into(), ForwardKind::Beam);
        for law in [trilinear(None), trilinear(Some(4.0))] {
            let r = fit_region(&job, &law, &[]).unwrap();
            assert_eq!(r.names(), TRILINEAR_DEFAULT_FACTORS);
            for (f, v) in r.factors.iter().zip([0.3564, 0.6661, 0.5934]) {
                assert_eq!(f.scale, Scale::Log);
                assert!((f.range[0] * 1.5 - v).abs() < 1e-12 && (f.range[1] / 1.5 - v).abs() < 1e-12);
            }
            // the rotatable design's lowest G₁ (1.5^-1.682 of it) against v₀ = (τ₁ + τ₂)/K₀
            let lowest_g_tip = 0.3564 * 1.5f64.powf(-(8.0f64).powf(0.25));
            assert!(2.0 * lowest_g_tip / 35.0 > (35.0 + 0.6661) / 1e4);
        }
        let fixed = ["g_tip".to_string()];
        let r = fit_region(&job, &trilinear(None), &fixed).unwrap();
        assert_eq!(r.names(), ["tau_bridge", "g_bridge"]);
    }

    /// `--tau-range`, `--k0-range` and `--k0-scale` belong to the bilinear law's default
    /// factors: given for a law without τ_cr they are refused by name (they were ignored), and
    /// --factor, which replaces them, still fits that law.
    #[test]
    fn the_bilinear_ranges_are_refused_for_a_law_without_them() {
        let plain = FitJob::new("e.csv".into(), ForwardKind::Beam);
        for (job, given) in [
            (
                FitJob {
                    tau_range: Some(ParamRange::new(8.0, 16.0)),
                    ..plain.clone()
                },
                "got --tau-range given",
            ),
            (
                FitJob {
                    k0_range: Some(ParamRange::new(1e3, 1e4)),
                    k0_scale: Some(Scale::Linear),
                    ..plain.clone()
                },
                "got --k0-range, --k0-scale given",
            ),
        ] {
            let e = fit_region(&job, &trilinear(None), &[]).unwrap_err().to_string();
            assert!(
                e.contains("--factor") && e.contains("g_tip") && e.contains(given),
                "{e}"
            );
            assert_eq!(fit_region(&job, &bilinear(), &[]).unwrap().names(), ["tau_i", "k0_i"]);
        }
        let with_factor = FitJob {
            factors: vec!["tau_bridge=0.4,1".parse().unwrap()],
            ..plain
        };
        assert_eq!(
            fit_region(&with_factor, &trilinear(None), &[]).unwrap().names(),
            ["tau_bridge"]
        );
    }

    /// `--tolerance` chooses the first pass's spacings for the strongest tip the fit tries:
    /// the top of the tip strength's range where it is a factor, the config's own where not
    /// (a trilinear law's τ₁ was replaced by the bilinear default's 16 MPa, a coarser zone).
    #[test]
    fn the_tolerance_spacings_are_chosen_for_the_strongest_tip_of_the_fit() {
        let config =
            |name: &str| read_dcb_config(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs").join(name)).unwrap();
        let (paper, hartlen) = (config("paper_mode1_a50.toml"), config("hartlen_dcb06.toml"));
        let job = |factors: &[&str]| FitJob {
            factors: factors.iter().map(|f| f.parse().unwrap()).collect(),
            ..FitJob::new("e.csv".into(), ForwardKind::Beam)
        };
        assert_eq!(strongest_tip(&job(&[]), &paper).unwrap(), DEFAULT_TAU_RANGE[1]);
        let given = FitJob {
            tau_range: Some(ParamRange::new(9.0, 21.0)),
            ..job(&[])
        };
        assert_eq!(strongest_tip(&given, &paper).unwrap(), 21.0);
        assert_eq!(
            strongest_tip(&job(&["gc=0.2,0.4", "tau_cr=5,30"]), &paper).unwrap(),
            30.0
        );
        assert_eq!(
            strongest_tip(&job(&["gc=0.2,0.4"]), &paper).unwrap(),
            paper.cohesive.tau_mpa
        );
        assert_eq!(strongest_tip(&job(&[]), &hartlen).unwrap(), 35.0);
        assert_eq!(
            strongest_tip(&job(&["tau_tip=20,45", "g_tip=0.3,0.4"]), &hartlen).unwrap(),
            45.0
        );
    }

    #[test]
    fn distribution_numbers_are_those_of_table2() {
        assert_eq!(TABLE2.map(|d| d.number), [1, 2, 3]);
        let job = FitJob::new("missing.csv".into(), ForwardKind::Ssph);
        let e = fit_distributions(&job, &[4], &crate::workflow::Silent)
            .unwrap_err()
            .to_string();
        assert!(e.contains("distributions") && e.contains("got 4"), "{e}");
        // the distributions are the SSPH model's: the beam model has none
        let beam = FitJob::new("missing.csv".into(), ForwardKind::Beam);
        let e = fit_distributions(&beam, &[1], &crate::workflow::Silent)
            .unwrap_err()
            .to_string();
        assert!(e.contains("the beam model has none"), "{e}");
        let e = fit(&FitJob { lambda: -0.1, ..job }, &crate::workflow::Silent)
            .unwrap_err()
            .to_string();
        assert!(e.contains("0 ≤ λ ≤ 1") && e.contains("-0.1"), "{e}");
    }
}
