//! The `reduce` run: read every file, reduce every specimen, pool (library form of
//! `czm-fit reduce`; the outputs are written by [`crate::report::write_reduce_outputs`]).
use std::path::PathBuf;

use super::plausibility::crack_extension;
use super::record::reloads_after_break;
use super::WorkflowError;
use crate::error::InputError;
use crate::io::{build_summary, read_experiment_with, ExtraColumn, IoError, RecordFormat, ReduceConfig, Summary};
use crate::reduction::{
    likely_cause, pool, reduce_specimen, CleaningOptions, GiMethod, Locus, Mode, Pooled, SpecimenReduction, RATIO_ERROR,
};

/// Relative difference between the modulus a specimen's C^(1/3) slope implies and the one
/// used beyond which [`ReduceRun::modulus_warnings`] warns.
const APPARENT_MODULUS_TOLERANCE: f64 = 0.05;

/// The arguments of `czm-fit reduce`: the record files and the specimen, from a config, or
/// from the three values, each value replacing the config's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReduceJob {
    /// Test record files (CSV).
    pub files: Vec<PathBuf>,
    /// Specimen config (TOML); None: all of `width_mm`, `arm_thickness_mm`, `modulus_mpa`.
    pub config: Option<PathBuf>,
    /// Specimen width B \[mm\].
    pub width_mm: Option<f64>,
    /// Arm thickness h \[mm\].
    pub arm_thickness_mm: Option<f64>,
    /// Young's modulus E \[MPa\] (the config's plane_strain still applies).
    pub modulus_mpa: Option<f64>,
    /// G_I formula instead of the config's.
    pub g_i_method: Option<GiMethod>,
    /// How the files are laid out; each field given replaces the config's `[record]` one.
    pub format: RecordFormat,
    /// How every specimen is cleaned before it is reduced.
    pub cleaning: CleaningOptions,
    /// Reduce even a specimen whose compliance does not fit the specimen's beam
    /// (`--skip-plausibility`): [`ReduceRun::implausible`]'s errors become warnings.
    pub skip_plausibility: bool,
}

/// Builds the specimen of `job` (config, then its values and its record format), validates
/// it and reduces every file with [`reduce_files`].
///
/// # Errors
/// [`WorkflowError::Input`] without a config and one of the three values; an unreadable or
/// invalid specimen ([`WorkflowError::Io`], [`WorkflowError::Specimen`]); the errors of
/// [`reduce_files`].
pub fn reduce(job: &ReduceJob) -> Result<ReduceRun, WorkflowError> {
    let mut cfg = match (&job.config, job.width_mm, job.arm_thickness_mm, job.modulus_mpa) {
        (Some(p), ..) => ReduceConfig::from_file(p)?,
        (None, Some(b), Some(h), Some(e)) => ReduceConfig::new(b, h, e),
        _ => {
            return Err(InputError::Requirement {
                field: "specimen",
                requirement: "a config, or all of width_mm, arm_thickness_mm and modulus_mpa",
                value: "neither".into(),
            }
            .into())
        }
    };
    if let Some(b) = job.width_mm {
        cfg.width_mm = b;
    }
    if let Some(h) = job.arm_thickness_mm {
        cfg.arm_thickness_mm = h;
    }
    if let Some(e) = job.modulus_mpa {
        cfg.modulus_mpa = e;
    }
    if let Some(m) = job.g_i_method {
        cfg.g_i_method = m;
    }
    let format = cfg.record.format(&job.format);
    (cfg.record.delimiter, cfg.record.columns) = (format.delimiter, format.columns);
    cfg.validate().map_err(WorkflowError::Specimen)?;
    let run = reduce_files(&job.files, &cfg, &job.cleaning)?;
    match run.implausible().into_iter().next() {
        Some((file, why)) if !job.skip_plausibility => Err(WorkflowError::Implausible { file, why }),
        _ => Ok(run),
    }
}

/// The result of a reduce run, before anything is written.
#[derive(Clone, Debug)]
pub struct ReduceRun {
    /// The settings used.
    pub config: ReduceConfig,
    /// One reduction per specimen, in input order.
    pub reductions: Vec<SpecimenReduction>,
    /// The extra columns of each specimen (row-aligned with its records).
    pub extras: Vec<Vec<ExtraColumn>>,
    /// Pooled mode I, mode II and mixed-mode results.
    pub pooled: [Option<Pooled>; 3],
    /// The Eq. 6.1 locus (config values, else the pooled mode I/II results).
    pub locus: Option<Locus>,
    /// The summary that `summary.json` holds.
    pub summary: Summary,
    /// What the records themselves raise (an appended second test, a crack column that is
    /// the extension a − a₀), one per specimen and cause.
    pub record_warnings: Vec<String>,
}

impl ReduceRun {
    /// The specimens ("file (specimen name)", why) whose measured compliance does not fit the specimen's beam:
    /// ρ = C_rec / C_CBT = E / E_app (the modulus used over the one the C^(1/3) slope implies,
    /// Eq. 3.2's compliance being ∝ 1/E) outside the plausibility check's error window
    /// [`RATIO_ERROR`], as the fit's check of the initial compliance refuses it
    /// (docs/records.md): a load in kN or an opening in inches read as N and mm, or the
    /// record of another specimen. Its G would be off by the same factor.
    pub fn implausible(&self) -> Vec<(String, String)> {
        let used = self.summary.modulus.used_mpa;
        (self.summary.specimens.iter())
            .filter_map(|s| {
                let ratio = used / s.apparent_modulus_mpa?;
                (!(RATIO_ERROR[0]..=RATIO_ERROR[1]).contains(&ratio)).then(|| {
                    (
                        format!("{} (specimen {})", s.file, s.specimen),
                        format!(
                            "its compliance is ρ = {ratio:.3e} times the specimen's beam theory (the C^(1/3) slope \
                             implies E = {:.4e} MPa against {used:.0} MPa); allowed {}–{}: {}",
                            used / ratio,
                            RATIO_ERROR[0],
                            RATIO_ERROR[1],
                            likely_cause(ratio)
                        ),
                    )
                })
            })
            .collect()
    }

    /// One warning per specimen whose fitted Δ is negative: the C^(1/3)-against-a line meets
    /// C = 0 ahead of the load line, where beam theory's root rotation puts it behind (Δ > 0,
    /// Williams: about 0.6–1 h); the line then rests on too little growth, or on growth where
    /// the compliance rises with an R-curve rather than with a (a record cut before its
    /// plateau), and every CBT G of the specimen is biased by (a + Δ)'s error.
    pub fn delta_warnings(&self) -> Vec<String> {
        (self.summary.specimens.iter())
            .filter(|s| s.delta_source == "fit" && s.delta_mm < 0.0)
            .map(|s| {
                format!(
                    "{}: the C^(1/3)-against-a line gives Δ = {:.3} mm < 0 (beam theory's root rotation puts \
                     it behind the load line, Δ > 0): too little crack growth for the line, or a record cut before \
                     its plateau; its CBT G is biased (give specimen.crack_correction_mm, or use the whole record)",
                    s.specimen, s.delta_mm
                )
            })
            .collect()
    }

    /// One warning per specimen whose C^(1/3) slope implies a modulus more than 5 % from
    /// the one used: Eq. 3.2 and the measured compliance then disagree, and G_I from Eq. 3.2
    /// may be biased (see docs/reduce.md); the compliance form does not use the modulus, a
    /// model of the specimen does.
    pub fn modulus_warnings(&self) -> Vec<String> {
        let used = self.summary.modulus.used_mpa;
        self.summary
            .specimens
            .iter()
            .filter_map(|s| {
                let e_app = s
                    .apparent_modulus_mpa
                    .filter(|e| (e / used - 1.0).abs() > APPARENT_MODULUS_TOLERANCE)?;
                // what the gap means depends on the G_I formula the reduction used
                let meaning = match self.config.g_i_method {
                    GiMethod::Modulus => "G_I from Eq. 3.2 may be biased, compare g_i_method = \"compliance\"",
                    GiMethod::Compliance => {
                        "G_I (the compliance form) does not use it, but a model of the specimen at this modulus \
                         does: calibrate it (czm-fit calibrate)"
                    }
                };
                Some(format!(
                    "{}: the C^(1/3) slope implies E = {e_app:.0} MPa ({:+.1} % from the modulus used); {meaning}",
                    s.specimen,
                    100.0 * (e_app / used - 1.0)
                ))
            })
            .collect()
    }
}

/// Reads every file with the config's `[record]` format, cleans every specimen with
/// `cleaning` (the `[record]` toe where it asks for none) and reduces it with one config (library form of `czm-fit reduce`); each
/// specimen's receipt is its summary's `record_cleaning`.
///
/// # Errors
/// The first [`IoError`] met (reading, cleaning, or the reduction of a specimen).
pub fn reduce_files(
    files: &[PathBuf],
    config: &ReduceConfig,
    cleaning: &CleaningOptions,
) -> Result<ReduceRun, IoError> {
    let beam = config.beam()?;
    let opts = config.options();
    if files.is_empty() {
        return Err(IoError::Invalid {
            file: "--exp".into(),
            message: "no experiment file given".into(),
        });
    }
    // the same file twice would be pooled twice (one specimen counted as two)
    if let Some((_, k)) = super::repeated_file(files) {
        return Err(IoError::Invalid {
            file: files[k].display().to_string(),
            message: "given twice: each record file may be reduced once".into(),
        });
    }
    let (mut reductions, mut extras, mut receipts) = (Vec::new(), Vec::new(), Vec::new());
    let mut record_warnings = Vec::new();
    for f in files {
        let format = config.record.format(&RecordFormat::default());
        for raw in read_experiment_with(f, &format)? {
            let (exp, receipt) = raw.cleaned(&config.record.cleaning(cleaning))?;
            let name = &raw.records.specimen;
            // specimens are named by their file's stem (and specimen column): one name, two records
            if let Some(other) = reductions.iter().find(|r: &&SpecimenReduction| &r.specimen == name) {
                return Err(IoError::Invalid {
                    file: f.display().to_string(),
                    message: format!(
                        "its specimen is named {name}, as {}'s: the pooled results would mix them; rename one file",
                        other.source
                    ),
                });
            }
            record_warnings.extend(reloads_after_break(&raw.records, &receipt).map(|w| format!("{name}: {w}")));
            record_warnings.extend(crack_extension(&exp.records, beam.arm_thickness).map(|w| format!("{name}: {w}")));
            reductions.push(reduce_specimen(&exp.records, &beam, &opts)?);
            extras.push(exp.extra);
            receipts.push(receipt);
        }
    }
    let pooled = [
        pool(&reductions, Mode::ModeI),
        pool(&reductions, Mode::ModeII),
        pool(&reductions, Mode::Mixed),
    ];
    let locus = config.locus(
        pooled[0].as_ref().map(|p| p.g.mean),
        pooled[1].as_ref().map(|p| p.g.mean),
    );
    let mut summary = build_summary(config, &reductions, &pooled, locus.as_ref());
    for (s, receipt) in summary.specimens.iter_mut().zip(receipts) {
        s.record_cleaning = Some(receipt);
    }
    Ok(ReduceRun {
        config: config.clone(),
        reductions,
        extras,
        pooled,
        locus,
        summary,
        record_warnings,
    })
}
