//! Files in and out: test records (polars CSV), the reduce specimen config (TOML) and the
//! reduce outputs (`summary.json`, `r_curve.csv`, figures).
//!
//! ```text
//! experiments/*.csv ─► read_experiment ─► TestRecords ─► reduction ─► write_reduce_outputs
//! configs/*.toml    ─► ReduceConfig::from_file ─► Beam, ReductionOptions
//! DIR/summary.json  ─► gic_from_summary (G_Ic for the fit)
//! ```
mod experiment;
mod reduce_config;
mod reduce_report;
mod summary;

pub use experiment::{read_curve_records, read_experiment, Experiment, ExtraColumn};
pub use reduce_config::ReduceConfig;
pub use reduce_report::{gic_from_summary, reduce_files, write_reduce_outputs, ReduceRun};
pub use summary::{
    LocusSummary, ModulusSummary, PooledSummaries, PooledSummary, SpecimenSummary, Summary, PLATEAU_RULE,
};

/// Errors of reading and writing files; each names the file, and the line and column
/// where a value is at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// The file cannot be opened or read.
    #[error("{file}: cannot read: {message}")]
    Open {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
    /// The CSV parser failed.
    #[error("{file}: CSV error: {message}")]
    Csv {
        /// File.
        file: String,
        /// Parser message.
        message: String,
    },
    /// The file has a header but no records.
    #[error("{file}: no records")]
    Empty {
        /// File.
        file: String,
    },
    /// A required column is missing.
    #[error("{file}: missing column '{column}' (columns found: {found})")]
    MissingColumn {
        /// File.
        file: String,
        /// Missing column.
        column: String,
        /// Columns present.
        found: String,
    },
    /// A column of a known quantity in another unit.
    #[error("{file}: column '{column}' is not in an accepted unit; use '{expected}'")]
    UnknownUnit {
        /// File.
        file: String,
        /// Offending column.
        column: String,
        /// The accepted name.
        expected: String,
    },
    /// A cell that is missing or not a finite number.
    #[error("{file}, line {line}, column {column}: '{text}': {why}")]
    BadValue {
        /// File.
        file: String,
        /// Line in the file (1-based).
        line: usize,
        /// Column.
        column: String,
        /// Cell text.
        text: String,
        /// Reason.
        why: String,
    },
    /// A config or summary that does not parse or validate.
    #[error("{file}: {message}")]
    Invalid {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
    /// The reduction refused the records.
    #[error(transparent)]
    Reduction(#[from] crate::reduction::ReductionError),
    /// Writing an output failed.
    #[error("{file}: cannot write: {message}")]
    Write {
        /// File.
        file: String,
        /// Reason.
        message: String,
    },
}

/// Reads and validates a DCB case (`configs/*.toml`).
///
/// # Errors
/// [`IoError::Open`] or [`IoError::Invalid`] naming the file and the field.
pub fn read_dcb_config(path: &std::path::Path) -> Result<crate::specimen::DcbConfig, IoError> {
    read_toml(path, crate::specimen::DcbConfig::validate)
}

/// Reads a TOML file into `T` and validates it; every error names the file.
pub(crate) fn read_toml<T: serde::de::DeserializeOwned, E: std::fmt::Display>(
    path: &std::path::Path,
    validate: impl Fn(&T) -> Result<(), E>,
) -> Result<T, IoError> {
    let file = path.display().to_string();
    let invalid = |message: String| IoError::Invalid {
        file: file.clone(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| IoError::Open {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let cfg: T = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    validate(&cfg).map_err(|e| invalid(e.to_string()))?;
    Ok(cfg)
}

/// Reads a load–displacement curve (`displacement_mm`, `load_N`) as (opening, load) pairs.
pub fn read_load_curve(path: &std::path::Path) -> Result<Vec<(f64, f64)>, IoError> {
    let specimens = read_curve_records(path)?;
    let records = &specimens
        .first()
        .ok_or(IoError::Empty {
            file: path.display().to_string(),
        })?
        .records;
    Ok(records
        .opening
        .iter()
        .copied()
        .zip(records.load1.iter().copied())
        .collect())
}
