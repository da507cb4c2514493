//! How a job reads its record: the reader's format, then the cleaning with its receipt.
use std::path::Path;

use super::WorkflowError;
use crate::io::{read_curve_records_with, IoError, RecordFormat, SpecimenRecord};
use crate::reduction::{CleaningOptions, CleaningReceipt};

/// The first specimen of a load–displacement record (crack length optional), read with
/// `format` and cleaned with `cleaning`: the record every fit and `simulate --reference`
/// use, and what the cleaning removed and changed.
///
/// # Errors
/// [`WorkflowError::Io`] for a file that cannot be read with `format`;
/// [`WorkflowError::Reduction`] when the cleaning refuses the record.
pub(crate) fn cleaned_curve(
    path: &Path,
    format: &RecordFormat,
    cleaning: &CleaningOptions,
) -> Result<(SpecimenRecord, CleaningReceipt), WorkflowError> {
    let specimens = read_curve_records_with(path, format)?;
    let first = specimens.first().ok_or_else(|| IoError::Empty {
        file: path.display().to_string(),
    })?;
    Ok(first.cleaned(cleaning)?)
}
