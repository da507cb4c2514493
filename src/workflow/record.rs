//! How a job reads its record: the reader's format, then the cleaning with its receipt,
//! then the plausibility check against the job's specimen.
use std::path::Path;

use super::plausibility::{check_record, RecordCheck};
use super::WorkflowError;
use crate::io::{read_curve_records_with, IoError, RecordFormat};
use crate::reduction::{CleaningOptions, CleaningReceipt, TestRecords};
use crate::specimen::DcbConfig;

/// A record read, cleaned and checked: the first specimen of a load–displacement file.
pub(crate) struct CheckedRecord {
    /// The records as read, before the cleaning (for the figure of what it removed).
    pub raw: TestRecords,
    /// The cleaned records.
    pub records: TestRecords,
    /// What the cleaning removed and changed.
    pub receipt: CleaningReceipt,
    /// The record against the specimen.
    pub check: RecordCheck,
}

impl CheckedRecord {
    /// (opening δ \[mm\], load F₁ \[N\]) pairs: the mode I record of a fit or of
    /// `simulate --reference`.
    pub fn load_curve(&self) -> Vec<(f64, f64)> {
        let r = &self.records;
        r.opening.iter().copied().zip(r.load1.iter().copied()).collect()
    }

    /// (δ₁ \[mm\], F₁ \[N\]) pairs: the top arm of a mode II record.
    pub fn arm_curve(&self) -> Vec<(f64, f64)> {
        let r = &self.records;
        r.delta1.iter().copied().zip(r.load1.iter().copied()).collect()
    }
}

/// The first specimen of the record at `path` (crack length optional), read with `format`,
/// cleaned with `cleaning` and checked against `specimen`, the config `command` fits or
/// compares it with (`skip`: what would be an error is a warning).
///
/// # Errors
/// [`WorkflowError::Io`] for a file that cannot be read with `format`;
/// [`WorkflowError::Reduction`] when the cleaning refuses the record;
/// [`WorkflowError::Implausible`] when the record does not fit the specimen.
pub(crate) fn checked_record(
    path: &Path,
    format: &RecordFormat,
    cleaning: &CleaningOptions,
    specimen: &DcbConfig,
    command: &str,
    skip: bool,
) -> Result<CheckedRecord, WorkflowError> {
    let mut specimens = read_curve_records_with(path, format)?;
    if specimens.is_empty() {
        return Err(IoError::Empty {
            file: path.display().to_string(),
        }
        .into());
    }
    let raw = specimens.swap_remove(0);
    let (cleaned, receipt) = raw.cleaned(cleaning)?;
    let check = check_record(path, &cleaned.records, specimen, command, skip)?;
    Ok(CheckedRecord {
        raw: raw.records,
        records: cleaned.records,
        receipt,
        check,
    })
}
