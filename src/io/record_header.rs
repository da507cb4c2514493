//! Where a record's header is, and the row of units a machine may write under it.
//!
//! ```text
//! header     the first line (neither blank nor a comment) that holds the columns the
//!            layout needs; the lines before it are a machine's preamble (Bluehill's
//!            `Sample ID,DCB-01`, a date, the specimen's width) and are skipped. The search
//!            stops at the first row of numbers (the data began: the first line's error is
//!            the one reported) and after MAX_PREAMBLE_LINES lines.
//! units row  the line right after the header when every column the layout reads holds a
//!            text there: `(mm)`, `[kN]`, `s` (brackets and case are ignored). A column whose
//!            unit nothing states (a map entry without `:unit`) takes the row's; a unit the
//!            map or a fixed name (`load_N`) states must agree with it; a text that is not a
//!            unit of the column's dimension is an error.
//! ```
use super::delimited::{detect_delimiter, is_blank, split_cells, Numbers};
use super::record_columns::{layout, Layout, Role};
use super::record_format::RecordFormat;
use super::units::{Dimension, Unit};
use super::IoError;

/// How many lines (neither blank nor comments) may come before the header: a test
/// machine's preamble holds a few tens (sample, operator, date, dimensions, method).
const MAX_PREAMBLE_LINES: usize = 100;

/// A record's header: its separator, trimmed column names and reading plan.
pub(crate) struct Header {
    pub(crate) sep: u8,
    pub(crate) names: Vec<String>,
    pub(crate) plan: Layout,
}

/// Finds the header among the first lines of `lines` (module doc), consuming them.
///
/// # Errors
/// [`IoError::Empty`] without a line; otherwise the first line's error when no line before
/// the data holds the columns (so a file without a preamble gets the message it always got).
pub(crate) fn find_header<'a>(
    file: &str,
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    format: &RecordFormat,
    require_crack: bool,
) -> Result<Header, IoError> {
    let mut first_error = None;
    let mut cells = Vec::new();
    for (line, text) in lines.filter(|(_, l)| !is_blank(l)).take(MAX_PREAMBLE_LINES) {
        let sep = format.delimiter.unwrap_or_else(|| detect_delimiter(text)).byte();
        let attempt = split_cells(text, sep, &mut cells)
            .map_err(|why| IoError::BadLine {
                file: file.to_string(),
                line,
                why,
            })
            .and_then(|()| {
                let names: Vec<String> = cells.iter().map(|c| c.trim().to_string()).collect();
                layout(file, line, &names, format, require_crack).map(|plan| (names, plan))
            });
        match attempt {
            Ok((names, plan)) => return Ok(Header { sep, names, plan }),
            Err(e) => {
                // an invalid map fails on every line; a row of numbers is the data
                let last = matches!(e, IoError::Format { .. }) || is_number_row(&cells, sep);
                first_error.get_or_insert(e);
                if last {
                    break;
                }
            }
        }
    }
    Err(first_error.unwrap_or_else(|| IoError::Empty { file: file.to_string() }))
}

/// True when every cell of a line with at least one value is a number.
fn is_number_row(cells: &[std::borrow::Cow<'_, str>], sep: u8) -> bool {
    let mut numbers = Numbers::new(sep);
    let mut values = cells.iter().map(|c| c.trim()).filter(|c| !c.is_empty()).peekable();
    values.peek().is_some() && values.all(|c| matches!(numbers.parse(c), Ok(Some(_))))
}

/// The plan with the units of the row under the header, when `text` is one (module doc);
/// `None` when it is not (a column the layout reads holds a number or nothing there).
///
/// # Errors
/// [`IoError::BadValue`] naming the line and column of a text that is not a unit of the
/// column's dimension, or of a unit that differs from the one the map or the name states.
pub(crate) fn units_row(
    file: &str,
    (line, text): (usize, &str),
    header: &Header,
    format: &RecordFormat,
) -> Result<Option<Layout>, IoError> {
    let mut cells = Vec::new();
    if split_cells(text, header.sep, &mut cells).is_err() {
        return Ok(None);
    }
    let cell = |j: usize| cells.get(j).map_or("", |c| c.trim());
    let read: Vec<usize> = (0..header.names.len())
        .filter(|&j| matches!(header.plan.roles[j], Role::Number(_) | Role::Crack))
        .collect();
    let mut numbers = Numbers::new(header.sep);
    if read
        .iter()
        .any(|&j| cell(j).is_empty() || numbers.parse(cell(j)).is_ok())
    {
        return Ok(None);
    }
    let mut plan = header.plan.clone();
    for &j in &read {
        let column = &header.names[j];
        let written = cell(j);
        let bad = |why: String| IoError::BadValue {
            file: file.to_string(),
            line,
            column: column.clone(),
            text: written.to_string(),
            why,
        };
        let (stated, dimension) = stated_unit(format, column);
        let unit = unbracketed(written)
            .parse::<Unit>()
            .ok()
            .filter(|u| u.dimension() == dimension)
            .ok_or_else(|| {
                bad(format!(
                    "the line under the header reads as a row of units, and this is not a unit of {} \
                     (allowed: {})",
                    match dimension {
                        Dimension::Length => "length",
                        Dimension::Force => "force",
                        Dimension::Time => "time",
                    },
                    Unit::allowed(Some(dimension))
                ))
            })?;
        let factor = match (plan.roles[j], stated) {
            (_, Some(s)) if s != unit => {
                return Err(bad(format!(
                    "the row of units under the header says {}, the {} says {}",
                    unit.name(),
                    if format.columns.is_some() {
                        "column map"
                    } else {
                        "column's name"
                    },
                    s.name()
                )))
            }
            (Role::Number(k), _) => &mut plan.numbers[k].1,
            (_, _) => &mut plan.crack.as_mut().expect("a crack role has its column").1,
        };
        *factor = unit.factor() * factor.signum();
    }
    Ok(Some(plan))
}

/// A unit written `(mm)`, `[kN]`, `{s}` or bare.
fn unbracketed(text: &str) -> &str {
    let t = text.trim();
    [('(', ')'), ('[', ']'), ('{', '}')]
        .iter()
        .find_map(|&(open, close)| t.strip_prefix(open).and_then(|r| r.strip_suffix(close)))
        .unwrap_or(t)
        .trim()
}

/// The unit a column's values are in before any row of units, and its dimension: the map's
/// (`Force:kN`; `None` when the entry has no unit), or the fixed name's (`load_N`).
fn stated_unit(format: &RecordFormat, column: &str) -> (Option<Unit>, Dimension) {
    match &format.columns {
        Some(map) => map
            .entries()
            .into_iter()
            .find_map(|(_, dimension, spec)| {
                let spec = spec.as_ref().filter(|s| s.column == column)?;
                Some((spec.unit, dimension?))
            })
            .expect("a column the layout reads is in the map, with a dimension"),
        None => {
            let unit = column
                .rsplit_once('_')
                .and_then(|(_, u)| u.parse::<Unit>().ok())
                .expect("a fixed column name ends in its unit");
            (Some(unit), unit.dimension())
        }
    }
}
