//! Readers of DCB test records (CSV, through polars) into plain [`TestRecords`].
//!
//! ```text
//! mode I:      displacement_mm, load_N, crack_length_mm       (δ = δ₁+δ₂, F₁ = F₂ = load)
//! mixed mode:  delta1_mm, delta2_mm, load1_N, load2_N, crack_length_mm
//! optional:    specimen (several specimens in one file), any other column (kept as text)
//! ```
//!
//! Lines starting with `#` are comments. The file is mixed mode as soon as one of the four
//! mixed-mode columns is present, and then all four are required. A column named after a
//! known quantity with another unit (`load_kN`, `crack_length_in`, or no unit) is refused.
//! An empty `crack_length_mm` cell means "not measured"; an empty cell elsewhere, a text
//! that is not a number, NaN or infinity is an error naming the file, line and column.
use std::io::Cursor;
use std::path::Path;

use polars::prelude::*;

use super::IoError;
use crate::reduction::{ColumnNames, TestRecords};

/// Quantities with a fixed unit: (quantity, unit). A column `quantity_unit` must use it.
const UNITS: [(&str, &str); 7] = [
    ("displacement", "mm"),
    ("load", "N"),
    ("crack_length", "mm"),
    ("delta1", "mm"),
    ("delta2", "mm"),
    ("load1", "N"),
    ("load2", "N"),
];
const MIXED: [&str; 4] = ["delta1_mm", "delta2_mm", "load1_N", "load2_N"];

/// A column that is not one of the record columns, kept as text.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtraColumn {
    /// Column name.
    pub name: String,
    /// One value per record (`None` where empty).
    pub values: Vec<Option<String>>,
}

/// The records of one specimen and the extra columns of its file.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecimenRecord {
    /// Records in mm and N.
    pub records: TestRecords,
    /// Every other column, row-aligned with the records.
    pub extra: Vec<ExtraColumn>,
}

/// Checks a column name against the unit table.
fn check_unit(file: &str, name: &str) -> Result<(), IoError> {
    for (quantity, unit) in UNITS {
        let bad = name == quantity
            || name
                .strip_prefix(quantity)
                .and_then(|r| r.strip_prefix('_'))
                .is_some_and(|u| u != unit);
        if bad {
            return Err(IoError::UnknownUnit {
                file: file.to_string(),
                column: name.to_string(),
                expected: format!("{quantity}_{unit}"),
            });
        }
    }
    Ok(())
}

/// Lines (1-based) of the header and data rows: every line that is not a comment (polars
/// reads a blank line as a row of empty cells). When the count does not match the table,
/// rows are numbered as if there were no comments.
fn data_lines(text: &str) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#'))
        .map(|(k, _)| k + 1)
        .collect()
}

/// Reads the specimens of one CSV file (one, or one per value of a `specimen` column, in
/// order of first appearance). Specimen names are the file stem, or `stem:value`.
///
/// # Errors
/// [`IoError`] naming the file, and the line and column where a value is at fault.
pub fn read_experiment(path: &Path) -> Result<Vec<SpecimenRecord>, IoError> {
    read_records(path, true)
}

/// Like [`read_experiment`] for a load–displacement curve: `crack_length_mm` may be absent
/// (every crack length is then "not measured").
pub fn read_curve_records(path: &Path) -> Result<Vec<SpecimenRecord>, IoError> {
    read_records(path, false)
}

fn read_records(path: &Path, require_crack: bool) -> Result<Vec<SpecimenRecord>, IoError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| IoError::Open {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let lines = data_lines(&text);
    let csv_err = |e: PolarsError| IoError::Csv {
        file: file.clone(),
        message: e.to_string(),
    };
    let df = CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(Some(0))
        .with_parse_options(CsvParseOptions::default().with_comment_prefix(Some("#")))
        .into_reader_with_file_handle(Cursor::new(bytes.clone()))
        .finish()
        .map_err(csv_err)?;
    let names: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
    for name in &names {
        check_unit(&file, name)?;
    }
    let height = df.height();
    if height == 0 {
        return Err(IoError::Empty { file });
    }
    let line_of = |i: usize| {
        if lines.len() == height + 1 {
            lines[i + 1]
        } else {
            i + 2
        }
    };
    let text_column = |name: &str| -> Result<Vec<Option<String>>, IoError> {
        let col = df.column(name).map_err(csv_err)?;
        let s = col.str().map_err(csv_err)?;
        Ok((0..s.len()).map(|i| s.get(i).map(str::to_string)).collect())
    };
    let required = |name: &str| -> Result<Vec<Option<String>>, IoError> {
        if names.iter().any(|n| n == name) {
            text_column(name)
        } else {
            Err(IoError::MissingColumn {
                file: file.clone(),
                column: name.to_string(),
                found: names.join(","),
            })
        }
    };
    let number = |name: &str, i: usize, cell: &Option<String>, optional: bool| -> Result<Option<f64>, IoError> {
        let bad = |why: &str| IoError::BadValue {
            file: file.clone(),
            line: line_of(i),
            column: name.to_string(),
            text: cell.clone().unwrap_or_default(),
            why: why.to_string(),
        };
        match cell.as_deref().map(str::trim) {
            None | Some("") if optional => Ok(None),
            None | Some("") => Err(bad("missing value")),
            Some(t) => match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                Ok(_) => Err(bad("NaN or infinity is not a measurement")),
                Err(_) => Err(bad("not a number")),
            },
        }
    };
    let numbers = |name: &str, cells: &[Option<String>]| -> Result<Vec<f64>, IoError> {
        cells
            .iter()
            .enumerate()
            .map(|(i, c)| Ok(number(name, i, c, false)?.unwrap_or(f64::NAN)))
            .collect()
    };
    let mixed = MIXED.iter().any(|m| names.iter().any(|n| n == m));
    let (opening, delta1, load1, load2, columns) = if mixed {
        let d1 = numbers("delta1_mm", &required("delta1_mm")?)?;
        let d2 = numbers("delta2_mm", &required("delta2_mm")?)?;
        let f1 = numbers("load1_N", &required("load1_N")?)?;
        let f2 = numbers("load2_N", &required("load2_N")?)?;
        (
            d1.iter().zip(&d2).map(|(a, b)| a + b).collect::<Vec<_>>(),
            d1,
            f1,
            f2,
            ColumnNames::mixed(),
        )
    } else {
        let d = numbers("displacement_mm", &required("displacement_mm")?)?;
        let f = numbers("load_N", &required("load_N")?)?;
        let half = d.iter().map(|v| 0.5 * v).collect();
        (d, half, f.clone(), f, ColumnNames::mode_i())
    };
    let mut crack = Vec::with_capacity(height);
    if require_crack || names.iter().any(|n| n == "crack_length_mm") {
        let crack_cells = required("crack_length_mm")?;
        for (i, c) in crack_cells.iter().enumerate() {
            crack.push(number("crack_length_mm", i, c, true)?);
        }
    } else {
        crack.resize(height, None);
    }
    let used: Vec<&str> = if mixed {
        MIXED.to_vec()
    } else {
        vec!["displacement_mm", "load_N"]
    };
    let mut extra = Vec::new();
    for name in names
        .iter()
        .filter(|n| !used.contains(&n.as_str()) && *n != "crack_length_mm" && *n != "specimen")
    {
        extra.push(ExtraColumn {
            name: name.clone(),
            values: text_column(name)?,
        });
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| file.clone());
    let groups: Vec<(String, Vec<usize>)> = if names.iter().any(|n| n == "specimen") {
        let ids = text_column("specimen")?;
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, id) in ids.iter().enumerate() {
            let id = id.clone().unwrap_or_default().trim().to_string();
            if id.is_empty() {
                return Err(IoError::BadValue {
                    file: file.clone(),
                    line: line_of(i),
                    column: "specimen".into(),
                    text: String::new(),
                    why: "missing value".into(),
                });
            }
            match groups.iter_mut().find(|g| g.0 == id) {
                Some(g) => g.1.push(i),
                None => groups.push((id, vec![i])),
            }
        }
        groups
            .into_iter()
            .map(|(id, rows)| (format!("{stem}:{id}"), rows))
            .collect()
    } else {
        vec![(stem, (0..height).collect())]
    };
    let take = |v: &[f64], rows: &[usize]| rows.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    Ok(groups
        .into_iter()
        .map(|(specimen, rows)| SpecimenRecord {
            records: TestRecords {
                specimen,
                source: file.clone(),
                lines: rows.iter().map(|&i| line_of(i)).collect(),
                opening: take(&opening, &rows),
                delta1: take(&delta1, &rows),
                load1: take(&load1, &rows),
                load2: take(&load2, &rows),
                crack_length: rows.iter().map(|&i| crack[i]).collect(),
                columns: columns.clone(),
            },
            extra: extra
                .iter()
                .map(|c| ExtraColumn {
                    name: c.name.clone(),
                    values: rows.iter().map(|&i| c.values[i].clone()).collect(),
                })
                .collect(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `text` to a temporary file, reads it, and removes the file (tests leave
    /// nothing behind).
    fn read_tmp(name: &str, text: &str) -> Result<Vec<SpecimenRecord>, IoError> {
        let dir = std::env::temp_dir().join(format!("czm-fit-exp-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let out = read_experiment(&p);
        let _ = std::fs::remove_file(&p);
        let _ = std::fs::remove_dir(&dir);
        out
    }

    fn err(name: &str, text: &str) -> String {
        read_tmp(name, text).unwrap_err().to_string()
    }

    #[test]
    fn unknown_unit_names_file_and_column() {
        let e = err("u.csv", "displacement_mm,load_kN,crack_length_mm\n0.1,1,5\n");
        assert!(
            e.contains("u.csv") && e.contains("load_kN") && e.contains("load_N"),
            "{e}"
        );
        let e = err("u2.csv", "displacement_mm,load,crack_length_mm\n0.1,1,5\n");
        assert!(e.contains("'load'"), "{e}");
    }

    #[test]
    fn missing_column_is_named() {
        let e = err("m.csv", "displacement_mm,load_N\n0.1,1\n");
        assert!(e.contains("m.csv") && e.contains("crack_length_mm"), "{e}");
        let e = err("m2.csv", "delta1_mm,delta2_mm,load1_N,crack_length_mm\n0.1,0.1,1,5\n");
        assert!(e.contains("load2_N"), "{e}");
    }

    #[test]
    fn bad_values_name_line_and_column() {
        let e = err(
            "n.csv",
            "# comment\ndisplacement_mm,load_N,crack_length_mm\n0.1,1,5\n0.2,nan,5\n",
        );
        assert!(
            e.contains("n.csv") && e.contains("line 4") && e.contains("load_N") && e.contains("NaN"),
            "{e}"
        );
        let e = err("t.csv", "displacement_mm,load_N,crack_length_mm\n0.1,abc,5\n");
        assert!(e.contains("line 2") && e.contains("not a number"), "{e}");
        let e = err("e.csv", "displacement_mm,load_N,crack_length_mm\n,1,5\n");
        assert!(e.contains("displacement_mm") && e.contains("missing value"), "{e}");
        let e = err(
            "b.csv",
            "# c\ndisplacement_mm,load_N,crack_length_mm\n0.1,1,5\n\n0.2,1,5\n",
        );
        assert!(e.contains("line 4") && e.contains("missing value"), "{e}");
        let e = err("z.csv", "displacement_mm,load_N,crack_length_mm\n");
        assert!(e.contains("no records"), "{e}");
    }

    #[test]
    fn mode_i_file_with_extra_columns_and_unmeasured_crack() {
        let exps = read_tmp(
            "ok.csv",
            "# c\ndisplacement_mm,load_N,crack_length_mm,note\n0.1,10,,a\n0.2,20,5.5,b\n",
        )
        .unwrap();
        assert_eq!(exps.len(), 1);
        let r = &exps[0].records;
        assert_eq!(r.specimen, "ok");
        assert_eq!(r.lines, vec![3, 4]);
        assert_eq!(r.opening, vec![0.1, 0.2]);
        assert_eq!(r.load1, r.load2);
        assert_eq!(r.crack_length, vec![None, Some(5.5)]);
        assert_eq!(exps[0].extra[0].name, "note");
        assert_eq!(
            exps[0].extra[0].values,
            vec![Some("a".to_string()), Some("b".to_string())]
        );
    }

    #[test]
    fn mixed_file_with_specimen_column_splits_specimens() {
        let text = "specimen,delta1_mm,delta2_mm,load1_N,load2_N,crack_length_mm\n\
                    A,0.2,-0.1,10,4,80\nB,0.4,-0.2,20,8,80\nA,0.4,-0.2,20,8,81\n";
        let exps = read_tmp("mm.csv", text).unwrap();
        assert_eq!(exps.len(), 2);
        let a = &exps[0].records;
        assert_eq!(a.specimen, "mm:A");
        assert_eq!(a.lines, vec![2, 4]);
        assert!((a.opening[1] - 0.2).abs() < 1e-15);
        assert_eq!((a.load1[1], a.load2[1]), (20.0, 8.0));
        assert_eq!(exps[1].records.crack_length, vec![Some(80.0)]);
    }
}
