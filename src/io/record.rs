//! The one reader of DCB test records: a CSV file (any separator, comments, quotes,
//! decimal commas) into plain [`TestRecords`] in mm and N, one per specimen.
//!
//! ```text
//! file ─► text layer (BOM, CRLF, '#' comments, separator, quotes, decimal mark; delimited)
//!      ─► header ─► layout (fixed names, or a column map with units; record_columns)
//!      ─► rows ─► δ, F₁, F₂, δ₁, a, time in mm, N, s ─► one SpecimenRecord per specimen
//! mode I:      δ = opening, δ₁ = δ/2, F₁ = F₂ = load
//! mixed mode:  δ = δ₁ + δ₂, F₁, F₂
//! rows         the header is the first line that holds the columns (a machine's preamble
//!              before it is skipped, a row of units under it read: record_header); blank
//!              lines after the last record are ignored, a blank line between records is
//!              a record with every value missing (an error)
//! cells        missing trailing cells are empty; cells beyond the header must be empty
//! crack length empty, NaN or nan: not measured (None)
//! elsewhere    an empty cell, a text, NaN or an infinity is an error
//! ```
//!
//! Every error names the file, the line (1-based, counting comments and the header) and
//! the column. The cost is linear in the number of rows (one pass over the text).
use std::collections::HashMap;
use std::path::Path;

use super::delimited::{decode, is_blank, is_comment, numbered_lines, split_cells, Numbers};
use super::record_columns::{Layout, Role};
use super::record_format::RecordFormat;
use super::record_header::{find_header, units_row};
use super::IoError;
use crate::reduction::{clean_records, CleaningOptions, CleaningReceipt, ReductionError, TestRecords};

/// A column that is not one of the record columns, kept as text.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtraColumn {
    /// Column name.
    pub name: String,
    /// One value per record (`None` where empty).
    pub values: Vec<Option<String>>,
}

/// The records of one specimen and the other columns of its file.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecimenRecord {
    /// Records in mm and N.
    pub records: TestRecords,
    /// Every column that is not read, row-aligned with the records.
    pub extra: Vec<ExtraColumn>,
    /// Test time \[s\] of each record, when a column map gives `time`.
    pub time_s: Option<Vec<f64>>,
}

impl SpecimenRecord {
    /// Cleans the records ([`clean_records`]) and keeps the extra columns and the time of
    /// the rows that remain.
    ///
    /// # Errors
    /// The [`ReductionError`] of [`clean_records`].
    pub fn cleaned(&self, options: &CleaningOptions) -> Result<(SpecimenRecord, CleaningReceipt), ReductionError> {
        let (records, receipt) = clean_records(&self.records, options)?;
        // The cleaned rows are input rows in input order: each line is found at or after
        // the row found for the one before.
        let (mut kept, mut next) = (Vec::with_capacity(records.len()), 0);
        for line in &records.lines {
            let k = (next..self.records.len())
                .find(|&k| self.records.lines[k] == *line)
                .unwrap_or(next);
            kept.push(k);
            next = k + 1;
        }
        let take = |v: &[Option<String>]| kept.iter().map(|&k| v[k].clone()).collect();
        Ok((
            SpecimenRecord {
                extra: (self.extra.iter())
                    .map(|e| ExtraColumn {
                        name: e.name.clone(),
                        values: take(&e.values),
                    })
                    .collect(),
                time_s: self.time_s.as_ref().map(|t| kept.iter().map(|&k| t[k]).collect()),
                records,
            },
            receipt,
        ))
    }
}

/// Reads the specimens of one file with the fixed column names (one specimen, or one per
/// value of a `specimen` column, in order of first appearance; named after the file stem,
/// or `stem:value`). The crack length is required.
///
/// # Errors
/// [`IoError`] naming the file, and the line and column where a value is at fault.
pub fn read_experiment(path: &Path) -> Result<Vec<SpecimenRecord>, IoError> {
    read_experiment_with(path, &RecordFormat::default())
}

/// [`read_experiment`] with a separator and a column map.
///
/// # Errors
/// As [`read_experiment`], and [`IoError::Format`] when the map has no crack length.
pub fn read_experiment_with(path: &Path, format: &RecordFormat) -> Result<Vec<SpecimenRecord>, IoError> {
    read_specimens(path, format, true)
}

/// Like [`read_experiment`] for a load–displacement curve: the crack length may be absent
/// (every crack length is then "not measured").
///
/// # Errors
/// As [`read_experiment`].
pub fn read_curve_records(path: &Path) -> Result<Vec<SpecimenRecord>, IoError> {
    read_curve_records_with(path, &RecordFormat::default())
}

/// [`read_curve_records`] with a separator and a column map.
///
/// # Errors
/// As [`read_experiment`].
pub fn read_curve_records_with(path: &Path, format: &RecordFormat) -> Result<Vec<SpecimenRecord>, IoError> {
    read_specimens(path, format, false)
}

/// Reads a load–displacement curve as (opening δ \[mm\], load F₁ \[N\]) pairs of the first
/// specimen of the file.
///
/// # Errors
/// As [`read_curve_records`].
pub fn read_load_curve(path: &Path) -> Result<Vec<(f64, f64)>, IoError> {
    read_load_curve_with(path, &RecordFormat::default())
}

/// [`read_load_curve`] with a separator and a column map.
///
/// # Errors
/// As [`read_curve_records`].
pub fn read_load_curve_with(path: &Path, format: &RecordFormat) -> Result<Vec<(f64, f64)>, IoError> {
    let specimens = read_curve_records_with(path, format)?;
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

/// The columns of one file, row by row, before they are split by specimen.
#[derive(Default)]
struct Rows {
    lines: Vec<usize>,
    numbers: Vec<Vec<f64>>,
    crack: Vec<Option<f64>>,
    extra: Vec<Vec<Option<String>>>,
    /// Specimen of each row (index into `specimens`), when there is a specimen column.
    group: Vec<usize>,
    specimens: Vec<String>,
}

fn read_specimens(path: &Path, format: &RecordFormat, require_crack: bool) -> Result<Vec<SpecimenRecord>, IoError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| IoError::Open {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let text = decode(&bytes);
    let mut lines = numbered_lines(&text).filter(|(_, l)| !is_comment(l)).peekable();
    let header = find_header(&file, &mut lines, format, require_crack)?;
    let plan = match lines.peek() {
        Some(&next) => match units_row(&file, next, &header, format)? {
            Some(plan) => {
                lines.next();
                plan
            }
            None => header.plan,
        },
        None => header.plan,
    };
    let (sep, names) = (header.sep, header.names);
    let mut cells = Vec::new();
    let bad_line = |line: usize, why: String| IoError::BadLine {
        file: file.clone(),
        line,
        why,
    };
    let mut rows = Rows {
        numbers: vec![Vec::new(); plan.numbers.len()],
        extra: vec![Vec::new(); plan.extra_names.len()],
        ..Rows::default()
    };
    let mut ids: HashMap<String, usize> = HashMap::new();
    let mut numbers = Numbers::new(sep);
    let mut blank = None;
    // the last line with content: one that ends before a column it must hold was cut while
    // the file was written (a cell cut inside its number is the cleaning's final break)
    let last_line = numbered_lines(&text)
        .filter(|(_, l)| !is_comment(l) && !is_blank(l))
        .map(|(n, _)| n)
        .last();
    for (line, text) in lines {
        if is_blank(text) {
            blank = blank.or(Some(line));
            continue;
        }
        if let Some(b) = blank {
            let why = "missing value (a blank line between records)".into();
            return Err(bad_value(&file, b, &plan.numbers[0].0, "", why));
        }
        split_cells(text, sep, &mut cells).map_err(|why| bad_line(line, why))?;
        // the last line, with fewer cells than the header: an empty cell at its end or beyond
        // was cut while the file was written
        let cut_from = (Some(line) == last_line && cells.len() < names.len()).then(|| cells.len().saturating_sub(1));
        if cells.iter().skip(names.len()).any(|c| !c.trim().is_empty()) {
            let why = format!("{} cells, but the header has {} columns", cells.len(), names.len());
            return Err(bad_line(line, why));
        }
        for (j, role) in plan.roles.iter().enumerate() {
            let cell = cells.get(j).map_or("", |c| c.trim());
            match *role {
                Role::Number(k) => {
                    let (name, factor) = &plan.numbers[k];
                    let v = number_cell(&mut numbers, cell)
                        .and_then(|v| physical(v * factor))
                        .map_err(|why| match cut_from {
                            Some(from) if j >= from && cell.is_empty() => format!(
                                "{why}: the file's last line ends before this column (a line cut while the file was \
                                 written? remove it)"
                            ),
                            _ => why,
                        })
                        .map_err(|why| bad_value(&file, line, name, cell, why))?;
                    rows.numbers[k].push(v);
                }
                Role::Crack => {
                    let (name, factor) = plan.crack.as_ref().map_or(("", 1.0), |(n, f)| (n.as_str(), *f));
                    let a = crack_cell(&mut numbers, cell)
                        .and_then(|a| a.map(|a| physical(a * factor)).transpose())
                        .map_err(|why| bad_value(&file, line, name, cell, why))?;
                    rows.crack.push(a);
                }
                Role::Specimen => {
                    if cell.is_empty() {
                        return Err(bad_value(&file, line, &names[j], cell, "missing value".into()));
                    }
                    let next = ids.len();
                    let g = *ids.entry(cell.to_string()).or_insert_with(|| {
                        rows.specimens.push(cell.to_string());
                        next
                    });
                    rows.group.push(g);
                }
                Role::Extra(k) => rows.extra[k].push((!cell.is_empty()).then(|| cell.to_string())),
                Role::Ignore => {}
            }
        }
        if plan.crack.is_none() {
            rows.crack.push(None);
        }
        rows.lines.push(line);
    }
    if rows.lines.is_empty() {
        return Err(IoError::Empty { file });
    }
    let specimens = split_specimens(path, &file, &plan, rows);
    if let Some(t) = plan.time {
        specimens
            .iter()
            .try_for_each(|s| check_time_order(&file, &plan.numbers[t].0, s))?;
    }
    Ok(specimens)
}

/// A mapped time column must not decrease within a specimen: the cleaning takes the rows in
/// file order as the order of the test (its loading envelope), so rows out of that order
/// are refused here, not reduced to the few that happen to pass their predecessors.
fn check_time_order(file: &str, column: &str, specimen: &SpecimenRecord) -> Result<(), IoError> {
    let Some(time) = &specimen.time_s else { return Ok(()) };
    let lines = &specimen.records.lines;
    match (1..time.len()).find(|&k| time[k] < time[k - 1]) {
        None => Ok(()),
        Some(k) => Err(bad_value(
            file,
            lines[k],
            column,
            &format!("{} s", time[k]),
            format!(
                "the time decreases from {} s at line {}: the rows are not in the order they were measured \
                 (sort the file by time)",
                time[k - 1],
                lines[k - 1]
            ),
        )),
    }
}

/// The largest magnitude a measured value may have once in mm, N or s: 10¹² (a 10⁶ km
/// opening, a 10⁹ kN load, 30 000 years of test). A larger value is a corrupt or overflowed
/// cell, not a measurement: refused with its line here rather than carried into a fit whose
/// objective overflows to infinity at every run.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// `v` [mm, N or s] when |v| ≤ [`MAX_MAGNITUDE`].
fn physical(v: f64) -> Result<f64, String> {
    if v.abs() <= MAX_MAGNITUDE {
        Ok(v)
    } else {
        Err(format!(
            "{v:e} is beyond any measurement (|value| ≤ {MAX_MAGNITUDE:e} in mm, N or s): a corrupt cell?"
        ))
    }
}

/// A measured value: finite, present.
fn number_cell(numbers: &mut Numbers, cell: &str) -> Result<f64, String> {
    match numbers.parse(cell)? {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err("NaN or infinity is not a measurement".into()),
        None => Err("missing value".into()),
    }
}

/// A crack length: `None` (not measured) when empty or NaN; an infinity is an error.
fn crack_cell(numbers: &mut Numbers, cell: &str) -> Result<Option<f64>, String> {
    match numbers.parse(cell)? {
        Some(v) if v.is_infinite() => Err("infinity is not a measurement".into()),
        Some(v) if v.is_nan() => Ok(None),
        a => Ok(a),
    }
}

fn bad_value(file: &str, line: usize, column: &str, text: &str, why: String) -> IoError {
    IoError::BadValue {
        file: file.to_string(),
        line,
        column: column.to_string(),
        text: text.to_string(),
        why,
    }
}

/// One [`SpecimenRecord`] per specimen, rows in file order.
fn split_specimens(path: &Path, file: &str, plan: &Layout, rows: Rows) -> Vec<SpecimenRecord> {
    let stem = path
        .file_stem()
        .map_or_else(|| file.to_string(), |s| s.to_string_lossy().to_string());
    let n = rows.lines.len();
    let groups: Vec<(String, Vec<usize>)> = if rows.specimens.is_empty() {
        vec![(stem, (0..n).collect())]
    } else {
        let mut g: Vec<(String, Vec<usize>)> = (rows.specimens.iter())
            .map(|s| (format!("{stem}:{s}"), Vec::new()))
            .collect();
        for (i, &k) in rows.group.iter().enumerate() {
            g[k].1.push(i);
        }
        g
    };
    let take = |v: &[f64], idx: &[usize]| idx.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let num = &rows.numbers;
    let (opening, delta1, load1, load2): (Vec<f64>, Vec<f64>, &[f64], &[f64]) = if plan.mixed {
        let d: Vec<f64> = num[0].iter().zip(&num[1]).map(|(a, b)| a + b).collect();
        (d, num[0].clone(), &num[2], &num[3])
    } else {
        (
            num[0].clone(),
            num[0].iter().map(|d| 0.5 * d).collect(),
            &num[1],
            &num[1],
        )
    };
    groups
        .into_iter()
        .map(|(specimen, idx)| SpecimenRecord {
            records: TestRecords {
                specimen,
                source: file.to_string(),
                lines: idx.iter().map(|&i| rows.lines[i]).collect(),
                opening: take(&opening, &idx),
                delta1: take(&delta1, &idx),
                load1: take(load1, &idx),
                load2: take(load2, &idx),
                crack_length: idx.iter().map(|&i| rows.crack[i]).collect(),
                columns: plan.columns.clone(),
                initial_window: None,
            },
            extra: (plan.extra_names.iter().zip(&rows.extra))
                .map(|(name, values)| ExtraColumn {
                    name: name.clone(),
                    values: idx.iter().map(|&i| values[i].clone()).collect(),
                })
                .collect(),
            time_s: plan.time.map(|t| take(&num[t], &idx)),
        })
        .collect()
}

#[cfg(test)]
#[path = "record_tests.rs"]
mod tests;
