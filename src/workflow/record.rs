//! How a job reads its record: the reader's format, then the cleaning with its receipt,
//! then the plausibility check against the job's specimen.
use std::path::Path;

use super::plausibility::{check_record, RecordCheck};
use super::WorkflowError;
use crate::io::{read_curve_records_with, IoError, RecordFormat};
use crate::reduction::{CleaningOptions, CleaningReceipt, TestRecords};
use crate::specimen::DcbConfig;

/// A record read, cleaned and checked: the first specimen of a load–displacement file.
#[derive(Debug)]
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
/// cleaned with `cleaning` (each with the specimen config's `[record]` defaults where the
/// command line gave none) and checked against `specimen`, the config `command` fits or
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
    let mut specimens = read_curve_records_with(path, &specimen.record.format(format)).map_err(|e| match e {
        IoError::MissingColumn {
            file,
            column,
            found,
            example,
            ..
        } if format.columns.is_none() && specimen.record.columns.is_some() => IoError::MissingColumn {
            file,
            column,
            found,
            example,
            map_from: "; the column map is the config's [record] table (--columns overrides it)".into(),
        },
        e => e,
    })?;
    if specimens.is_empty() {
        return Err(IoError::Empty {
            file: path.display().to_string(),
        }
        .into());
    }
    let raw = specimens.swap_remove(0);
    let (cleaned, receipt) = raw.cleaned(&specimen.record.cleaning(cleaning))?;
    let mut check = check_record(path, &cleaned.records, specimen, command, skip)?;
    check.warnings.extend(reloads_after_break(&raw.records, &receipt));
    Ok(CheckedRecord {
        raw: raw.records,
        records: cleaned.records,
        receipt,
        check,
    })
}

/// The rows after a record's final break load again to this fraction of its peak or more
/// before [`reloads_after_break`] warns: a broken DCB carries a few per cent of its peak.
const RELOAD_FRACTION: f64 = 0.5;

/// The warning for a record whose rows after its final break (removed by the cleaning) load
/// again to [`RELOAD_FRACTION`] of the peak or more: a second test appended to the file,
/// of which only the first is used.
pub(crate) fn reloads_after_break(raw: &TestRecords, receipt: &CleaningReceipt) -> Option<String> {
    let span = receipt.after_break.as_ref()?;
    let (line, load) = (raw.lines.iter().zip(&raw.load1))
        .filter(|(l, _)| (span.first_line..=span.last_line).contains(l))
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    (*load >= RELOAD_FRACTION * receipt.peak_load_n).then(|| {
        format!(
            "after its final break (line {}) the record loads again, to {load:.4} N at line {line} ({:.0} % of its \
             peak): a second test appended to the file? Only the rows before the break are used; give each test its \
             own file",
            span.first_line,
            100.0 * load / receipt.peak_load_n
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduction::ToeMode;

    /// The §5.1 specimen with a `[record]` table for files `Disp,Force` whose toe is
    /// compensated by the steepest line.
    fn series_config() -> DcbConfig {
        let text = format!(
            "{}\n[record]\ncolumns = {{ opening = \"Disp\", load = \"Force:kN\" }}\ntoe = \"steepest\"\n",
            include_str!("../../configs/paper_mode1_a50.toml")
        );
        toml::from_str(&text).unwrap()
    }

    /// A record in kN that stiffens: δ = 0.06 P below 15 N, δ = 0.3 + 0.04 P up to 40 N,
    /// then softening.
    fn stiffening_file(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("czm-fit-series-record-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut text = String::from("Disp,Force\n");
        for j in 0..=300 {
            let d = 0.01 * j as f64;
            let p = if d <= 0.9 {
                d / 0.06
            } else if d <= 1.9 {
                (d - 0.3) / 0.04
            } else {
                40.0 + (d - 1.9) / 0.04 - 25.0 * (d - 1.9).powi(2)
            };
            text.push_str(&format!("{d},{}\n", p / 1000.0));
        }
        let path = dir.join("record.csv");
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn a_configs_record_table_reads_and_cleans_unless_the_command_line_says_otherwise() {
        let cfg = series_config();
        let path = stiffening_file("defaults");
        let none = (RecordFormat::default(), CleaningOptions::default());
        let r = checked_record(&path, &none.0, &none.1, &cfg, "the mode I fit", true).unwrap();
        // the config's columns, the load in kN, and its steepest toe line: the 0.3 mm shift
        assert_eq!(r.receipt.toe.mode, ToeMode::Steepest);
        assert!((r.receipt.toe.shift_mm - 0.3).abs() < 1e-9, "{:?}", r.receipt.toe);
        assert!(r.records.initial_window.is_some() && (r.receipt.peak_load_n - 46.25).abs() < 1e-9);
        // the command line's --toe wins
        let off = CleaningOptions {
            toe: Some(ToeMode::Off),
            ..CleaningOptions::default()
        };
        let r = checked_record(&path, &none.0, &off, &cfg, "the mode I fit", true).unwrap();
        assert_eq!((r.receipt.toe.mode, r.receipt.toe.shift_mm), (ToeMode::Off, 0.0));
        assert_eq!(r.records.initial_window, None);
        // a written config keeps the table, and reads back the same
        let written = toml::to_string(&cfg).unwrap();
        assert!(
            written.contains("[record]") && written.contains("toe = \"steepest\""),
            "{written}"
        );
        assert!(written.contains("load = \"Force:kN\""), "{written}");
        assert_eq!(toml::from_str::<DcbConfig>(&written).unwrap().record, cfg.record);
        std::fs::remove_dir_all(path.parent().unwrap()).ok();
    }

    /// A second test appended to a record is removed with the rows after the first one's final
    /// break, and a warning says so (the file was used without a word); the record alone
    /// has no such warning.
    #[test]
    fn a_second_test_appended_to_a_record_is_named() {
        let cfg: DcbConfig = toml::from_str(include_str!("../../configs/paper_mode1_a50.toml")).unwrap();
        let one = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/mode1.csv");
        let text = std::fs::read_to_string(&one).unwrap();
        let dir = std::env::temp_dir().join(format!("czm-fit-appended-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let two = dir.join("two.csv");
        std::fs::write(&two, format!("{text}{}", text.split_once('\n').unwrap().1)).unwrap();
        let none = (RecordFormat::default(), CleaningOptions::default());
        let warned = |path: &std::path::Path| {
            let r = checked_record(path, &none.0, &none.1, &cfg, "the mode I fit", false).unwrap();
            r.check.warnings.iter().any(|w| w.contains("a second test appended"))
        };
        assert!(warned(&two));
        assert!(!warned(&one));
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A file without the columns of the config's map is refused with the map's source; the
    /// same file read with the command line's map that misses too is not told about the config.
    #[test]
    fn a_missing_column_names_the_configs_record_table_as_the_maps_source() {
        let cfg = series_config();
        let dir = std::env::temp_dir().join(format!("czm-fit-series-record-{}-missing", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("other.csv");
        std::fs::write(&path, "Extension,Load\n0,0\n1,10\n2,15\n").unwrap();
        let none = (RecordFormat::default(), CleaningOptions::default());
        let e = checked_record(&path, &none.0, &none.1, &cfg, "the mode I fit", true)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "missing column 'Disp' (columns found: Extension,Load); the column map is the config's [record]"
            ),
            "{e}"
        );
        let given = RecordFormat::with_columns("opening=Ext,load=Load".parse().unwrap());
        let e = checked_record(&path, &given, &none.1, &cfg, "the mode I fit", true)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("missing column 'Ext'") && !e.contains("config's [record]"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_record_table_with_an_unknown_toe_or_field_is_refused_by_name() {
        let base = include_str!("../../configs/paper_mode1_a50.toml");
        for (table, says) in [
            ("toe = \"sideways\"", "off, auto, steepest"),
            ("toe = 0.1\nseparator = \";\"", "separator"),
        ] {
            let e = toml::from_str::<DcbConfig>(&format!("{base}\n[record]\n{table}\n")).unwrap_err();
            assert!(e.to_string().contains(says), "{table}: {e}");
        }
        let given = toml::from_str::<DcbConfig>(&format!("{base}\n[record]\ntoe = {{ shift = 0.25 }}\n")).unwrap();
        assert_eq!(given.record.toe, Some(ToeMode::Shift(0.25)));
    }
}
