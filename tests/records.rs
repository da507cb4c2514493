//! The measured DCB records of `data/real/hartlen_dcb` (D. Hartlen,
//! `DCHartlen/CompliantCrackEquivalenceMethods`, MIT licence): read with a column map and
//! cleaned with a receipt, as the folder's README describes them (CRLF, backward steps of
//! the displacement, crack lengths that jitter back, a soft toe; a₀ in row 1).
//!
//! The data are read from `../shared/data/real/` and never copied into the project; where
//! that folder is absent (a user's clone) each test says that it skipped and passes.
use std::path::{Path, PathBuf};

use czm_fit::io::{read_experiment_with, ColumnMap, RecordFormat, SpecimenRecord};
use czm_fit::reduction::{median, reduce_specimen, Beam, CleaningOptions, ReductionOptions, ToeMode};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/real/hartlen_dcb");

/// The cleaning of the measured records: the defaults with the toe compensated (they have
/// a soft toe; the default leaves the toe, for records that have none).
fn cleaning() -> CleaningOptions {
    CleaningOptions {
        toe: Some(ToeMode::Auto),
        ..CleaningOptions::default()
    }
}

/// (file, data rows, a₀ of row 1 \[mm\], the author's median G_I for a − a₀ > 5 mm \[N/mm\]),
/// as the README gives them.
const RECORDS: [(&str, usize, f64, f64); 3] = [
    ("DCB-01_Toughness.csv", 377, 37.64, 0.997),
    ("DCB-06_Toughness.csv", 2407, 41.53, 0.996),
    ("DCB-09_Toughness.csv", 848, 41.25, 0.924),
];

/// The record read with `opening=Disp,load=Force,crack=CrackExt`, or `None` (with a note)
/// when the shared data are not there.
fn hartlen(file: &str) -> Option<SpecimenRecord> {
    let path = PathBuf::from(DIR).join(file);
    if !Path::new(DIR).is_dir() {
        eprintln!("skipped: {DIR} is absent (the measured records are not part of a clone)");
        return None;
    }
    let map: ColumnMap = "opening=Disp,load=Force,crack=CrackExt".parse().unwrap();
    let mut specimens = read_experiment_with(&path, &RecordFormat::with_columns(map)).unwrap();
    assert_eq!(specimens.len(), 1);
    specimens.pop()
}

#[test]
fn hartlen_records_are_read_with_a_column_map() {
    for (file, rows, a0, _) in RECORDS {
        let Some(s) = hartlen(file) else { return };
        let r = &s.records;
        assert_eq!(r.len(), rows, "{file}");
        assert_eq!(r.lines[0], 2, "{file}: the header is line 1, CRLF read as one line end");
        assert!(
            (r.crack_length[0].unwrap() - a0).abs() < 0.005,
            "{file}: a₀ {:?}",
            r.crack_length[0]
        );
        assert_eq!(
            (r.opening[0], r.load1[0]),
            (0.0, 0.0),
            "{file}: row 1 is the unloaded origin"
        );
        let names: Vec<&str> = s.extra.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["Time", "G_I"], "{file}: the other columns are kept as text");
        assert!(
            r.opening.windows(2).any(|w| w[1] <= w[0]),
            "{file}: the raw record steps back"
        );
    }
}

#[test]
fn hartlen_records_clean_to_the_loading_envelope_with_a_receipt() {
    for (file, _, a0, _) in RECORDS {
        let Some(s) = hartlen(file) else { return };
        let raw = &s.records;
        let (clean, receipt) = s.cleaned(&cleaning()).unwrap();
        eprintln!("{}", receipt.summary());
        let c = &clean.records;
        c.validate().unwrap();
        assert!(c.opening.windows(2).all(|w| w[1] > w[0]), "{file}: strictly increasing");
        assert!((c.crack_length[0].unwrap() - a0).abs() < 0.005, "{file}: a₀ kept");
        // Every raw row that does not pass the running maximum of the opening is in the
        // receipt: a backward-step run or the rows after the last maximum (the README's
        // "steps backwards by up to 0.1 mm at a few rows").
        let mut top = f64::NEG_INFINITY;
        let back: Vec<usize> = (0..raw.len())
            .filter(|&j| {
                let behind = raw.opening[j] <= top;
                top = top.max(raw.opening[j]);
                behind
            })
            .map(|j| raw.lines[j])
            .collect();
        let spans: Vec<_> = receipt
            .backward_steps
            .iter()
            .chain(&receipt.after_last_opening_maximum)
            .collect();
        assert_eq!(spans.iter().map(|s| s.rows).sum::<usize>(), back.len(), "{file}");
        assert!(back
            .iter()
            .all(|l| spans.iter().any(|s| (s.first_line..=s.last_line).contains(l))));
        assert!(
            receipt.after_break.is_none() && receipt.leading.is_none(),
            "{file}: no break, no slack"
        );
        // The crack jitter is raised to the running maximum, within the scatter tolerance.
        let k = &receipt.crack;
        assert!(k.raised > 0 && k.largest_decrease_mm <= k.tolerance_mm && k.tolerance_from == "scatter");
        // A soft toe of a few hundredths of a mm, the initial loading line nearly exact.
        let t = &receipt.toe;
        assert!(
            t.shift_mm > 0.0 && t.shift_mm < 0.1 && t.r2.unwrap() > 0.99,
            "{file}: {t:?}"
        );
        assert!(
            t.rows_removed.is_some_and(|r| r.first_line == 2),
            "{file}: the old origin is removed"
        );
        assert_eq!(
            receipt.rows_in - receipt.rows_out,
            back.len() + t.rows_removed.map_or(0, |r| r.rows),
            "{file}: nothing else removed"
        );
    }
}

#[test]
fn cleaned_hartlen_records_reduce_to_the_authors_toughness() {
    // B 25 mm, h 2.7 mm (README); the compliance form of G_I does not use the modulus,
    // which the README calls uncertain (the nominal E_L is given for completeness).
    let beam = Beam::new(25.0, 2.7, 19_300.0).unwrap();
    for (file, _, _, author) in RECORDS {
        let Some(s) = hartlen(file) else { return };
        let (clean, _) = s.cleaned(&cleaning()).unwrap();
        let r = reduce_specimen(&clean.records, &beam, &ReductionOptions::default()).unwrap();
        let a0 = clean.records.crack_length[0].unwrap();
        let g: Vec<f64> = r.points.iter().filter(|p| p.a - a0 > 5.0).map(|p| p.g_i).collect();
        let err = median(&g) / author - 1.0;
        eprintln!(
            "{file}: Δ {:.2} mm, median G_I (a − a₀ > 5 mm) {:.4} N/mm, author {author} ({:+.1} %)",
            r.delta,
            median(&g),
            100.0 * err
        );
        assert!(err.abs() < 0.03, "{file}: {err}");
    }
}
