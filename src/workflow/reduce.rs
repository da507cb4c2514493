//! The `reduce` run: read every file, reduce every specimen, pool (library form of
//! `czm-fit reduce`; the outputs are written by [`crate::report::write_reduce_outputs`]).
use std::path::PathBuf;

use crate::io::{build_summary, read_experiment, ExtraColumn, IoError, ReduceConfig, Summary};
use crate::reduction::{pool, reduce_specimen, Locus, Mode, Pooled, SpecimenReduction};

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
}

/// Reads and reduces every file with one config (library form of `czm-fit reduce`).
///
/// # Errors
/// The first [`IoError`] met (reading, or the reduction of a specimen).
pub fn reduce_files(files: &[PathBuf], config: &ReduceConfig) -> Result<ReduceRun, IoError> {
    let beam = config.beam()?;
    let opts = config.options();
    if files.is_empty() {
        return Err(IoError::Invalid {
            file: "--exp".into(),
            message: "no experiment file given".into(),
        });
    }
    // the same file twice would be pooled twice (one specimen counted as two)
    for (k, f) in files.iter().enumerate() {
        let canonical = |p: &PathBuf| std::fs::canonicalize(p).unwrap_or_else(|_| p.clone());
        if files[..k].iter().any(|g| canonical(g) == canonical(f)) {
            return Err(IoError::Invalid {
                file: f.display().to_string(),
                message: "given twice: each record file may be reduced once".into(),
            });
        }
    }
    let (mut reductions, mut extras) = (Vec::new(), Vec::new());
    for f in files {
        for exp in read_experiment(f)? {
            reductions.push(reduce_specimen(&exp.records, &beam, &opts)?);
            extras.push(exp.extra);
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
    let summary = build_summary(config, &reductions, &pooled, locus.as_ref());
    Ok(ReduceRun {
        config: config.clone(),
        reductions,
        extras,
        pooled,
        locus,
        summary,
    })
}
