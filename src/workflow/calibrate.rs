//! The `calibrate` job: the adherend modulus, or an effective a₀, that makes the forward
//! model's undamaged compliance match the record's initial linear part (library form of
//! `czm-fit calibrate`, and of `--calibrate` on the fit).
//!
//! ```text
//! record (format, cleaning) ─► initial line δ ≈ δ₀ + C_rec F over the toe window
//! config covering the record ─► elastic runs of the fit's own model ─► calibrated value
//! crack lengths in the record ─► CBT: E_app from the C^{1/3}-against-a slope (reduce's)
//!   ─► a warning when E_cal and E_app differ by more than CBT_MODULUS_MARGIN, with the
//!      effective a₀ that E_app needs (root rotation, loading blocks or a wrong a₀)
//! ```
use std::path::PathBuf;

use super::fit::ForwardKind;
use super::plausibility::RecordCheck;
use super::record::checked_record;
use super::WorkflowError;
use crate::analysis::{
    calibrate as solve, initial_line, Calibration, CalibrationTarget, InitialLine, CALIBRATION_WINDOW,
};
use crate::doe::ModeIForward;
use crate::error::InputError;
use crate::io::{read_dcb_config, record_label, RecordFormat};
use crate::par::Par;
use crate::reduction::{reduce_specimen, CleaningOptions, CleaningReceipt, ReductionOptions, TestRecords};
use crate::specimen::{DcbConfig, COARSE_RATIO, SQUARE_PEAK_ORDER};

/// Relative difference between the calibrated modulus and the one the record's
/// C^{1/3}-against-a slope implies beyond which the calibration warns.
///
/// The two see different things: the slope is blind to a constant offset of the crack
/// length (root rotation, loading blocks, a wrong a₀), the calibration at a₀ is not. Beam
/// theory, C^{1/3} ∝ (a + Δ)/E^{1/3}, turns a 10 % modulus difference into a 3.2 % difference
/// of C^{1/3}, i.e. an unexplained offset of about 3 % of a₀ (1.3 mm at a₀ = 40 mm): more
/// than a careful a₀ measurement misses, less than what changes a fit.
pub const CBT_MODULUS_MARGIN: f64 = 0.10;

/// Relative difference between a record's first crack length and the config's a₀ beyond
/// which the calibration warns (1 mm at a₀ = 50 mm: more than an a₀ measurement misses).
const A0_MARGIN: f64 = 0.02;

/// The arguments of `czm-fit calibrate`.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrateJob {
    /// The record (opening, load, optionally crack length).
    pub exp: PathBuf,
    /// How `exp` is laid out.
    pub format: RecordFormat,
    /// How `exp` is cleaned.
    pub cleaning: CleaningOptions,
    /// Load window of the initial line, fractions of the peak load; `None`: the cleaned
    /// record's `initial_window` (the steepest toe line's), else
    /// [`crate::analysis::CALIBRATION_WINDOW`].
    pub window: Option<[f64; 2]>,
    /// The DCB case (TOML) whose model is calibrated.
    pub config: PathBuf,
    /// What is calibrated.
    pub target: CalibrationTarget,
    /// The forward model (the fit's).
    pub model: ForwardKind,
    /// K₀ of the elastic runs \[N/mm³\] instead of the config's.
    pub k0: Option<f64>,
    /// Run even when the record does not fit the specimen (`--skip-plausibility`).
    pub skip_plausibility: bool,
}

/// The modulus implied by the record's compliance against its crack lengths (reduce's CBT).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CbtCheck {
    /// E_app = 2/(3k³I) from the slope k of C^{1/3} against a \[MPa\], as the config's E
    /// (converted back from E′ in plane strain).
    pub implied_modulus_mpa: f64,
    /// The crack-length correction Δ of the same line \[mm\].
    pub delta_mm: f64,
    /// R² of the line.
    pub r2: f64,
    /// E_cal/E_app − 1 (modulus calibrations only).
    pub relative_difference: Option<f64>,
    /// The a₀ that makes the model with E_app match the record's initial compliance \[mm\],
    /// computed when the difference exceeds [`CBT_MODULUS_MARGIN`].
    pub effective_crack_length_mm: Option<f64>,
}

/// A calibration and what its files need.
#[derive(Clone, Debug)]
pub struct CalibrationRun {
    /// The record as read.
    pub raw: TestRecords,
    /// The file lines of the rows the cleaning kept.
    pub kept_lines: Vec<usize>,
    /// The cleaned (opening, load) record.
    pub points: Vec<(f64, f64)>,
    /// What the cleaning removed and changed.
    pub record_cleaning: CleaningReceipt,
    /// The record against the specimen's beam theory (before the calibration).
    pub plausibility: RecordCheck,
    /// The record's name in figures.
    pub exp_label: String,
    /// The record's initial line.
    pub line: InitialLine,
    /// The calibration.
    pub calibration: Calibration,
    /// The CBT check (records with crack lengths), or why there is none.
    pub cbt: Result<CbtCheck, String>,
    /// Warnings (printed and in calibration.json).
    pub warnings: Vec<String>,
    /// The config with the calibrated value (written as calibrated.toml).
    pub config: DcbConfig,
    /// The inputs as calibration.json records them.
    pub inputs: serde_json::Value,
}

/// The forward model of `kind` for `cfg`.
pub(crate) fn forward_model(cfg: &DcbConfig, kind: ForwardKind) -> Result<ModeIForward, WorkflowError> {
    Ok(match kind {
        ForwardKind::Beam => ModeIForward::beam(cfg)?,
        ForwardKind::Ssph => ModeIForward::ssph(cfg, Par::default())?,
    })
}

/// `model` (of `cfg`) with `cfg`'s coarser level ([`DcbConfig::coarser_level`]) as its
/// [`crate::doe::ForwardModel::coarser`], built on first use, with the Richardson factor
/// 1/(r^p − 1) of that spacing ratio and the peak's order: the discretization term of the
/// uncertainty.
pub(crate) fn with_coarser_level(model: ModeIForward, cfg: &DcbConfig, kind: ForwardKind) -> ModeIForward {
    let factor = 1.0 / (COARSE_RATIO.powf(SQUARE_PEAK_ORDER) - 1.0);
    let coarse = cfg.coarser_level();
    model.with_coarser(move || forward_model(&coarse, kind).map_err(|e| e.to_string()), factor)
}

/// `cfg` with `target` set to `value`.
fn with_value(cfg: &DcbConfig, target: CalibrationTarget, value: f64) -> DcbConfig {
    let mut c = cfg.clone();
    match target {
        CalibrationTarget::Modulus => c.adherend = c.adherend.with_axial_modulus(value),
        CalibrationTarget::CrackLength => c.specimen.crack_length_mm = value,
    }
    c
}

/// The undamaged compliance of `cfg`'s model of `kind`, with the config's law and K₀ `k0`.
/// τ_cr only moves the onset, not the compliance: where the config's would make the law
/// inadmissible at this K₀ (τ_cr² ≥ 2 G_c K₀), the elastic run takes τ_cr = √(G_c K₀).
fn model_compliance(cfg: &DcbConfig, kind: ForwardKind, k0: f64) -> Result<f64, String> {
    cfg.validate().map_err(|e| e.to_string())?;
    let model = forward_model(cfg, kind).map_err(|e| e.to_string())?;
    let params = cfg.cohesive_params();
    let law = crate::cohesive::BilinearLaw::new(crate::cohesive::CohesiveParams {
        k0_i: k0,
        tau_i: params.tau_i.min((params.g_ic * k0).sqrt()),
        ..params
    })
    .map_err(|e| e.to_string())?;
    model.model().elastic_compliance(&law).map_err(|e| e.to_string())
}

/// Calibrates `target` of `cfg` (already covering the record) to the record's initial line:
/// the calibrated config, the line and the calibration. Used by [`calibrate`] and by the fit's
/// `--calibrate`.
///
/// # Errors
/// [`WorkflowError::Calibration`]: no initial line, a failed elastic run, no admissible value.
pub(crate) fn calibrate_config(
    cfg: &DcbConfig,
    kind: ForwardKind,
    points: &[(f64, f64)],
    window: [f64; 2],
    target: CalibrationTarget,
    k0: f64,
) -> Result<(DcbConfig, InitialLine, Calibration), WorkflowError> {
    InputError::require(
        window[0] >= 0.0 && window[0] < window[1] && window[1] <= 1.0,
        "window",
        "0 ≤ low < high ≤ 1 (fractions of the peak load)",
        format!("{window:?}"),
    )?;
    let line = initial_line(points, window)?;
    let nominal = match target {
        CalibrationTarget::Modulus => cfg.adherend.axial_modulus(),
        CalibrationTarget::CrackLength => cfg.specimen.crack_length_mm,
    };
    let mut calibration = solve(target, nominal, line.compliance_mm_per_n, |v| {
        model_compliance(&with_value(cfg, target, v), kind, k0)
    })?;
    if target == CalibrationTarget::Modulus {
        calibration.field = cfg.adherend.axial_modulus_field();
    }
    Ok((with_value(cfg, target, calibration.calibrated), line, calibration))
}

/// The CBT check of `records` against the calibrated `cfg` (module doc); `line` is the
/// record's initial line, for the effective a₀.
fn cbt_check(
    records: &TestRecords,
    cfg: &DcbConfig,
    calibration: &Calibration,
    job: &CalibrateJob,
    k0: f64,
) -> Result<CbtCheck, String> {
    let beam = cfg.cbt_beam().map_err(|e| e.to_string())?;
    let reduced = reduce_specimen(records, &beam, &ReductionOptions::default()).map_err(|e| e.to_string())?;
    let fit = reduced.fit.ok_or("the reduction used a given Δ")?;
    // apparent_modulus is E′ in plane strain, as the beam's modulus: back to the config's E
    let implied_modulus_mpa = beam.apparent_modulus(fit.line.slope) * cfg.adherend.axial_modulus() / beam.modulus;
    let relative_difference =
        (calibration.target == CalibrationTarget::Modulus).then(|| calibration.calibrated / implied_modulus_mpa - 1.0);
    let effective_crack_length_mm = match relative_difference {
        Some(d) if d.abs() > CBT_MODULUS_MARGIN => {
            let at_implied = with_value(cfg, CalibrationTarget::Modulus, implied_modulus_mpa);
            let a = solve(
                CalibrationTarget::CrackLength,
                cfg.specimen.crack_length_mm,
                calibration.record_compliance_mm_per_n,
                |a| {
                    model_compliance(
                        &with_value(&at_implied, CalibrationTarget::CrackLength, a),
                        job.model,
                        k0,
                    )
                },
            );
            a.ok().map(|c| c.calibrated)
        }
        _ => None,
    };
    Ok(CbtCheck {
        implied_modulus_mpa,
        delta_mm: fit.delta,
        r2: fit.line.r2,
        relative_difference,
        effective_crack_length_mm,
    })
}

/// The warnings of a calibration: a poor initial line, a large change, and a CBT mismatch
/// with what the data suggest (first crack length of the record against the config's a₀).
fn warnings(run: &CalibrationRun, records: &TestRecords, nominal_a0: f64) -> Vec<String> {
    let mut w = Vec::new();
    let c = &run.calibration;
    if run.line.r2 < 0.99 {
        w.push(format!(
            "the initial line has R² = {:.4} over {} rows: the record is not linear in the calibration window \
             (a soft toe or early nonlinearity); try --toe auto",
            run.line.r2, run.line.rows
        ));
    }
    let change = c.calibrated / c.nominal - 1.0;
    if change.abs() > 0.5 {
        w.push(format!(
            "the calibrated {} is {:+.0} % from the config's: a nominal value that does not describe this \
             specimen, or a record of another specimen or in other units",
            c.target.name(),
            100.0 * change
        ));
    }
    // a record that starts at another crack length than the config's a₀ is another specimen
    let first_crack = records.crack_length.iter().flatten().next().copied();
    let wrong_a0 = first_crack.filter(|a| (a - nominal_a0).abs() > A0_MARGIN * nominal_a0);
    if let Some(a) = wrong_a0 {
        w.push(format!(
            "the record's first crack length is {a:.2} mm but the config's a₀ is {nominal_a0:.2} mm: \
             set specimen.crack_length_mm to the specimen's a₀ before calibrating"
        ));
    }
    let Ok(cbt) = &run.cbt else { return w };
    let Some(d) = cbt.relative_difference.filter(|d| d.abs() > CBT_MODULUS_MARGIN) else {
        return w;
    };
    let why = match (wrong_a0, cbt.effective_crack_length_mm) {
        (Some(_), _) => "a wrong a₀ (above)".to_string(),
        (_, Some(a)) if a > nominal_a0 => format!(
            "with E_app the record's initial compliance needs a₀ = {a:.2} mm ({:+.2} mm): more root rotation \
             or shear than the model's (a laminate's low transverse shear modulus), compliance of the loading \
             blocks or hinges, or an a₀ measured too short",
            a - nominal_a0
        ),
        (_, Some(a)) => format!(
            "with E_app the record's initial compliance needs a₀ = {a:.2} mm ({:+.2} mm): a stiffer root than \
             the model's (a K₀ too low) or an a₀ measured too long",
            a - nominal_a0
        ),
        (_, None) => "no a₀ makes the model with E_app match the record".to_string(),
    };
    w.push(format!(
        "the calibrated modulus {:.0} MPa and the modulus the C^(1/3)-against-a slope implies, {:.0} MPa, \
         differ by {:+.1} % (margin {:.0} %): {why}",
        c.calibrated,
        cbt.implied_modulus_mpa,
        100.0 * d,
        100.0 * CBT_MODULUS_MARGIN
    ));
    w
}

/// Calibrates the specimen of `job.config` to `job.exp` (`czm-fit calibrate`).
///
/// # Errors
/// [`WorkflowError`]: an unreadable record or config, a record the cleaning refuses, an
/// invalid config, and the errors of the calibration.
pub fn calibrate(job: &CalibrateJob) -> Result<CalibrationRun, WorkflowError> {
    let cfg = read_dcb_config(&job.config)?;
    let mut record = checked_record(
        &job.exp,
        &job.format,
        &job.cleaning,
        &cfg,
        "calibrate",
        job.skip_plausibility,
    )?;
    record.check.answered_by_calibration();
    let r = &record.records;
    let points: Vec<(f64, f64)> = r.opening.iter().copied().zip(r.load1.iter().copied()).collect();
    let end = points.iter().map(|p| p.0).fold(0.0, f64::max);
    let cfg = cfg.covering(end);
    cfg.validate()?;
    let k0 = job.k0.unwrap_or(cfg.cohesive.k0_n_per_mm3);
    let window = (job.window.or(r.initial_window)).unwrap_or(CALIBRATION_WINDOW);
    let (calibrated, line, calibration) = super::with_identification_threads(Par::default(), || {
        calibrate_config(&cfg, job.model, &points, window, job.target, k0)
    })?;
    let cbt = if r.crack_length.iter().flatten().count() < 3 {
        Err("the record has fewer than 3 crack lengths".to_string())
    } else {
        cbt_check(r, &cfg, &calibration, job, k0)
    };
    let inputs = serde_json::json!({
        "experiment": job.exp.display().to_string(),
        "config": job.config.display().to_string(),
        "target": job.target,
        "model": format!("{:?}", job.model).to_lowercase(),
        "k0_n_per_mm3": k0,
        "window_of_peak_load": window,
    });
    let mut run = CalibrationRun {
        raw: record.raw.clone(),
        kept_lines: r.lines.clone(),
        points,
        record_cleaning: record.receipt.clone(),
        plausibility: record.check.clone(),
        exp_label: record_label(&job.exp)?,
        line,
        calibration,
        cbt,
        warnings: Vec::new(),
        config: calibrated,
        inputs,
    };
    run.warnings = warnings(&run, r, cfg.specimen.crack_length_mm);
    Ok(run)
}
