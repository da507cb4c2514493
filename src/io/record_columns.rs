//! Which header column holds which quantity: the fixed names, or a column map.
//!
//! ```text
//! no map   mode I   displacement_mm, load_N [, crack_length_mm]
//!          mixed    delta1_mm, delta2_mm, load1_N, load2_N [, crack_length_mm]
//!                   (mixed as soon as one of these four is present; then all four are needed)
//!          specimen optional;  a column named after a quantity in another unit or with no
//!                   unit (load_kN, crack_length_in, load) is refused
//! map      the mapped columns (ColumnMap), converted by their units; a column that is not
//!          in the map is never parsed, whatever its name or content
//! both     every other column is kept as text (extras); a column with an empty name (a
//!          trailing separator) is ignored; a used column must appear once in the header
//! ```
use super::record_format::{ColumnSpec, RecordFormat, RecordFormatError};
use super::IoError;
use crate::reduction::ColumnNames;

/// Quantities with a fixed unit when there is no map: (quantity, unit).
const FIXED_UNITS: [(&str, &str); 7] = [
    ("displacement", "mm"),
    ("load", "N"),
    ("crack_length", "mm"),
    ("delta1", "mm"),
    ("delta2", "mm"),
    ("load1", "N"),
    ("load2", "N"),
];
const MIXED: [&str; 4] = ["delta1_mm", "delta2_mm", "load1_N", "load2_N"];

/// What the reader does with one header column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// A number into slot k of [`Layout::numbers`].
    Number(usize),
    /// The crack length (`NaN` or empty: not measured).
    Crack,
    /// The specimen name.
    Specimen,
    /// Text into extra column k.
    Extra(usize),
    /// A column with an empty name.
    Ignore,
}

/// The reading plan of one file.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    /// One role per header column.
    pub(crate) roles: Vec<Role>,
    /// (column, factor to mm, N or s) of each numeric slot: δ, F (mode I) or δ₁, δ₂, F₁,
    /// F₂ (mixed), then the time when it is mapped.
    pub(crate) numbers: Vec<(String, f64)>,
    /// Mixed-mode slots.
    pub(crate) mixed: bool,
    /// Slot of the time, when mapped.
    pub(crate) time: Option<usize>,
    /// (column, factor to mm) of the crack length.
    pub(crate) crack: Option<(String, f64)>,
    /// Names of the extra columns.
    pub(crate) extra_names: Vec<String>,
    /// Column names for the records' messages.
    pub(crate) columns: ColumnNames,
}

/// Checks a column name against the fixed-unit table.
fn check_unit(file: &str, name: &str) -> Result<(), IoError> {
    for (quantity, unit) in FIXED_UNITS {
        let bad = name == quantity
            || name
                .strip_prefix(quantity)
                .and_then(|r| r.strip_prefix('_'))
                // a unit is one word: `mm,load_N` is a header split by the wrong separator
                .is_some_and(|u| u != unit && u.chars().all(char::is_alphanumeric));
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

/// A column to find: (name, role, factor, required).
type Wanted = (String, Role, f64, bool);

fn spec(s: &ColumnSpec) -> (String, f64) {
    (s.column.clone(), s.factor())
}

/// The plan for a header (`names` trimmed, in file order) read with `format`.
///
/// # Errors
/// [`IoError::UnknownUnit`] (no map), [`IoError::MissingColumn`], [`IoError::BadLine`] for a
/// used column that appears twice, [`IoError::Format`] for an invalid map or one without the
/// crack length when `require_crack`.
pub(crate) fn layout(
    file: &str,
    header_line: usize,
    names: &[String],
    format: &RecordFormat,
    require_crack: bool,
) -> Result<Layout, IoError> {
    let format_err = |source| IoError::Format {
        file: file.to_string(),
        source,
    };
    format.validate().map_err(format_err)?;
    let has = |c: &str| names.iter().any(|n| n == c);
    let (wanted, mixed, columns, time): (Vec<Wanted>, bool, ColumnNames, Option<usize>) = match &format.columns {
        None => {
            for n in names {
                check_unit(file, n)?;
            }
            let mixed = MIXED.iter().any(|m| has(m));
            let slots: &[&str] = if mixed { &MIXED } else { &["displacement_mm", "load_N"] };
            let mut w: Vec<Wanted> = (slots.iter().enumerate())
                .map(|(k, s)| (s.to_string(), Role::Number(k), 1.0, true))
                .collect();
            w.push(("crack_length_mm".into(), Role::Crack, 1.0, require_crack));
            w.push(("specimen".into(), Role::Specimen, 1.0, false));
            let c = if mixed {
                ColumnNames::mixed()
            } else {
                ColumnNames::mode_i()
            };
            (w, mixed, c, None)
        }
        Some(map) => {
            let mixed = map.is_mixed();
            let slots = if mixed {
                vec![&map.delta1, &map.delta2, &map.load1, &map.load2]
            } else {
                vec![&map.opening, &map.load]
            };
            let slots: Vec<(String, f64)> = slots.into_iter().flatten().map(spec).collect();
            let mut w: Vec<Wanted> = (slots.iter().enumerate())
                .map(|(k, (c, f))| (c.clone(), Role::Number(k), *f, true))
                .collect();
            if let Some(t) = &map.time {
                let (c, f) = spec(t);
                w.push((c, Role::Number(slots.len()), f, true));
            }
            match (&map.crack, require_crack) {
                (Some(c), _) => w.push((c.column.clone(), Role::Crack, spec(c).1, true)),
                (None, true) => {
                    return Err(format_err(RecordFormatError::Incomplete(
                        "this command needs the crack length: add crack=COLUMN to the column map".into(),
                    )))
                }
                (None, false) => {}
            }
            if let Some(s) = &map.specimen {
                w.push((s.column.clone(), Role::Specimen, 1.0, true));
            }
            let name = |k: usize| slots[k].0.clone();
            let c = ColumnNames {
                opening: if mixed {
                    format!("{}+{}", name(0), name(1))
                } else {
                    name(0)
                },
                load1: name(if mixed { 2 } else { 1 }),
                load2: name(if mixed { 3 } else { 1 }),
                crack_length: map
                    .crack
                    .as_ref()
                    .map_or("crack (not in the column map)".into(), |c| c.column.clone()),
            };
            (w, mixed, c, map.time.as_ref().map(|_| slots.len()))
        }
    };
    let mut roles = vec![Role::Ignore; names.len()];
    let (mut numbers, mut crack) = (Vec::new(), None);
    for (name, role, factor, required) in wanted {
        let at: Vec<usize> = (0..names.len()).filter(|&j| names[j] == name).collect();
        match at.as_slice() {
            [] if required => {
                let found = match names {
                    // one column holding a separator: the header was split by the wrong one
                    [only] if only.contains([',', ';', '\t']) => format!(
                        "one column '{only}': is the separator right? (--delimiter , ; or tab, default: detected)"
                    ),
                    [only] if only.trim().contains(' ') => format!(
                        "one column '{only}': columns separated by spaces are not read; the separator is , ; or tab"
                    ),
                    _ => names.join(","),
                };
                return Err(IoError::MissingColumn {
                    file: file.to_string(),
                    column: name,
                    found,
                    example: if mixed {
                        "delta1=Disp1,delta2=Disp2,load1=Force1,load2=Force2"
                    } else {
                        "opening=Disp,load=Force,crack=CrackExt"
                    },
                    map_from: String::new(),
                });
            }
            [] => continue,
            [j] => roles[*j] = role,
            _ => {
                return Err(IoError::BadLine {
                    file: file.to_string(),
                    line: header_line,
                    why: format!(
                        "column '{name}' appears {} times in the header; it must be unique",
                        at.len()
                    ),
                })
            }
        }
        match role {
            Role::Number(_) => numbers.push((name, factor)),
            Role::Crack => crack = Some((name, factor)),
            _ => {}
        }
    }
    let mut extra_names = Vec::new();
    for (j, n) in names.iter().enumerate() {
        if roles[j] == Role::Ignore && !n.is_empty() {
            roles[j] = Role::Extra(extra_names.len());
            extra_names.push(n.clone());
        }
    }
    Ok(Layout {
        roles,
        numbers,
        mixed,
        time,
        crack,
        extra_names,
        columns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::ColumnMap;

    fn names(s: &str) -> Vec<String> {
        s.split(',').map(str::to_string).collect()
    }

    fn with_map(header: &str, map: &str, require_crack: bool) -> Result<Layout, IoError> {
        let format = RecordFormat::with_columns(map.parse().unwrap());
        layout("f.csv", 3, &names(header), &format, require_crack)
    }

    #[test]
    fn headers_that_do_not_fit_are_errors() {
        let e = with_map("Disp,Force", "opening=Disp,load=Force", true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.csv") && e.contains("crack=COLUMN"), "{e}");
        let e = with_map("Disp,Load", "opening=Disp,load=Force", false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing column 'Force'") && e.contains("Disp,Load"), "{e}");
        // the map suggested is of the record's kind
        let fixed = |header: &str| {
            layout("f.csv", 1, &names(header), &RecordFormat::default(), false)
                .unwrap_err()
                .to_string()
        };
        let e = fixed("d1,delta2_mm,load1_N,load2_N");
        assert!(
            e.contains("missing column 'delta1_mm'") && e.contains("--columns delta1=Disp1,delta2="),
            "{e}"
        );
        let e = fixed("displacement_mm  load_N");
        assert!(e.contains("separated by spaces are not read"), "{e}");
        let e = fixed("displacement_mm,force");
        assert!(
            e.contains("missing column 'load_N'") && e.contains("--columns opening=Disp,load="),
            "{e}"
        );
        let e = with_map("Disp,Force,Disp", "opening=Disp,load=Force", false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3") && e.contains("'Disp' appears 2 times"), "{e}");
        let bad = RecordFormat {
            columns: Some(ColumnMap::default()),
            ..RecordFormat::default()
        };
        let e = layout("f.csv", 1, &names("a"), &bad, false).unwrap_err().to_string();
        assert!(e.contains("f.csv") && e.contains("got nothing"), "{e}");
        let e = layout(
            "f.csv",
            1,
            &names("displacement_mm,load,x"),
            &RecordFormat::default(),
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'load'") && e.contains("load_N"), "{e}");
    }

    #[test]
    fn a_map_reads_its_columns_and_keeps_the_rest_as_text() {
        let l = with_map(
            "Time,Disp,Force,CrackExt,load_kN,",
            "opening=Disp:in,load=Force:kN,crack=CrackExt,time=Time:ms",
            true,
        )
        .unwrap();
        assert_eq!(
            l.roles,
            [
                Role::Number(2),
                Role::Number(0),
                Role::Number(1),
                Role::Crack,
                Role::Extra(0),
                Role::Ignore
            ]
        );
        assert_eq!(
            l.numbers,
            [("Disp".into(), 25.4), ("Force".into(), 1000.0), ("Time".into(), 1e-3)]
        );
        assert_eq!((l.time, l.mixed), (Some(2), false));
        assert_eq!(l.crack, Some(("CrackExt".into(), 1.0)));
        assert_eq!(l.extra_names, ["load_kN"]);
        assert_eq!(
            (l.columns.opening.as_str(), l.columns.load2.as_str()),
            ("Disp", "Force")
        );
        let l = with_map("a,b,c,d,s", "delta1=a,delta2=b,load1=c,load2=d,specimen=s", false).unwrap();
        assert!(l.mixed && l.crack.is_none() && l.time.is_none());
        assert_eq!(l.roles[4], Role::Specimen);
        assert_eq!((l.columns.opening.as_str(), l.columns.load2.as_str()), ("a+b", "d"));
    }

    #[test]
    fn without_a_map_the_fixed_names_hold() {
        let f = RecordFormat::default();
        let l = layout(
            "f",
            1,
            &names("specimen,delta2_mm,delta1_mm,load1_N,load2_N,note"),
            &f,
            false,
        )
        .unwrap();
        assert!(l.mixed);
        assert_eq!(l.roles[..3], [Role::Specimen, Role::Number(1), Role::Number(0)]);
        assert_eq!(l.extra_names, ["note"]);
        assert_eq!(l.columns, ColumnNames::mixed());
        let l = layout("f", 1, &names("displacement_mm,load_N"), &f, false).unwrap();
        assert!(!l.mixed && l.crack.is_none());
    }
}
