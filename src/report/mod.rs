//! Writing results: JSON summaries, CSV tables and figures under an output folder.
//!
//! Everything is computed first and written last, into the staging folder of an
//! [`OutputFolder`] that the command opened before its work: an error or an interrupt never
//! leaves a half-written result folder, and a run never writes over its inputs.
mod bench;
mod calibrate;
mod fit;
mod forward;
mod mms;
mod mode2;
mod output_folder;
mod record;
mod reduce;

pub use bench::{write_coverage, write_identification, write_ladders, write_stress};
pub use calibrate::write_calibration;
pub use fit::{uncertainty_lines, write_failed_fit, write_fit, write_sweep, write_table4, FitChecks};
pub use forward::{
    curve_csv, write_cohesive_patch, write_partial_curve, write_pirondi, write_simulation, Simulation, PARTIAL_CURVE,
};
pub use mms::{write_mms_study, write_sensitivity};
pub use mode2::write_mode2_fit;
pub use output_folder::{clean_up_on_interrupt, refuse_unsafe_out, OutputError, OutputFolder, MANIFEST};
pub use record::cleaning_chart;
pub use reduce::write_reduce_outputs;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Error while writing results.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A summary could not be serialized.
    #[error("cannot serialize {what}: {source}")]
    Json {
        /// What was serialized.
        what: &'static str,
        /// The cause.
        source: serde_json::Error,
    },
}

/// A text as one CSV field (RFC 4180): quoted, its quotes doubled, when it holds a comma, a
/// quote or a line end (a level label `2,2,2,0.5`, a run's error message); as it is otherwise.
pub(crate) fn csv_field(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\"")).into()
    } else {
        text.into()
    }
}

/// Creates `dir` and writes `contents` to `dir/name`.
pub(crate) fn write_file(dir: &Path, name: &str, contents: &str) -> Result<PathBuf, ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let path = dir.join(name);
    std::fs::write(&path, contents).map_err(|source| ReportError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// A CSV table: header line and rows of numbers (full precision).
pub(crate) fn csv(header: &[String], rows: impl Iterator<Item = Vec<f64>>) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for row in rows {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_are_quoted_only_when_they_must_be() {
        assert_eq!(csv_field("graded"), "graded");
        assert_eq!(csv_field("2,2,2,0.5"), "\"2,2,2,0.5\"");
        assert_eq!(csv_field("a \"b\", c"), "\"a \"\"b\"\", c\"");
        assert_eq!(csv_field("two\nlines"), "\"two\nlines\"");
    }
}
