//! Tests of the cleaning rules on generated records: error paths first, then each rule,
//! then properties (a clean record passes unchanged; the result is strictly increasing).
use proptest::prelude::*;

use super::super::{clean_records, CleaningOptions, CleaningReceipt, ToeMode};
use crate::reduction::records::tests::records;
use crate::reduction::TestRecords;

/// A generated mode I DCB record: origin, linear loading δ = C₀·P to P = 100 N at
/// δ = 4 mm, then constant-G propagation P = 100 (4/δ)^{1/3} with a = 40 (δ/4)^{4/9} mm.
fn dcb(n: usize, step: f64) -> (Vec<f64>, Vec<f64>, Vec<Option<f64>>) {
    let d: Vec<f64> = (0..n).map(|j| j as f64 * step).collect();
    let p = d
        .iter()
        .map(|&x| if x <= 4.0 { 25.0 * x } else { 100.0 * (4.0 / x).cbrt() })
        .collect();
    let a = d
        .iter()
        .map(|&x| Some(40.0 * (x / 4.0).max(1.0).powf(4.0 / 9.0)))
        .collect();
    (d, p, a)
}

fn off() -> CleaningOptions {
    CleaningOptions {
        toe: Some(ToeMode::Off),
        ..CleaningOptions::default()
    }
}

fn auto() -> CleaningOptions {
    CleaningOptions {
        toe: Some(ToeMode::Auto),
        ..CleaningOptions::default()
    }
}

fn clean(r: &TestRecords, o: &CleaningOptions) -> (TestRecords, CleaningReceipt) {
    clean_records(r, o).unwrap()
}

fn err(r: &TestRecords, o: &CleaningOptions) -> String {
    clean_records(r, o).unwrap_err().to_string()
}

#[test]
fn options_out_of_range_are_refused_by_name() {
    type Break = (&'static str, fn(&mut CleaningOptions));
    let cases: [Break; 7] = [
        ("lead_fraction", |o| o.lead_fraction = 1.0),
        ("break_fraction", |o| o.break_fraction = -0.1),
        ("crack_tolerance", |o| o.crack_tolerance = Some(0.0)),
        ("crack_tolerance", |o| o.crack_tolerance = Some(f64::INFINITY)),
        ("toe shift", |o| o.toe = Some(ToeMode::Shift(f64::NAN))),
        ("toe_window", |o| o.toe_window = [0.5, 0.1]),
        ("toe_window", |o| o.toe_window = [0.1, 1.5]),
    ];
    let (d, p, a) = dcb(20, 0.5);
    let r = records(&d, &p, &a);
    for (field, break_it) in cases {
        let mut o = CleaningOptions::default();
        break_it(&mut o);
        let e = err(&r, &o);
        assert!(
            e.starts_with("requirement: cleaning:") && e.contains(field),
            "{field}: {e}"
        );
    }
    let e = "fast".parse::<ToeMode>().unwrap_err().to_string();
    assert!(e.contains("off, auto, steepest or a finite shift"), "{e}");
    assert_eq!("0.25".parse::<ToeMode>().unwrap(), ToeMode::Shift(0.25));
    assert_eq!(" auto".parse::<ToeMode>().unwrap(), ToeMode::Auto);
    assert_eq!("steepest".parse::<ToeMode>().unwrap(), ToeMode::Steepest);
}

#[test]
fn records_that_cannot_be_cleaned_are_errors() {
    let e = err(&records(&[0.0, 0.1], &[0.0, 0.0], &[None, None]), &off());
    assert!(
        e.contains("s.csv: cannot clean") && e.contains("no positive load"),
        "{e}"
    );
    let e = err(&records(&[0.0, f64::NAN], &[0.0, 1.0], &[None, None]), &off());
    assert!(e.contains("line 3") && e.contains("finite"), "{e}");
    let e = err(&records(&[1.0, 0.5, 0.2], &[1.0, 1.0, 1.0], &[None; 3]), &off());
    assert!(
        e.contains("1 of 3 rows remain") && e.contains("2 where the opening does not pass its earlier maximum"),
        "{e}"
    );
    assert!(!e.contains("negate"), "positive openings: {e}");
    // openings recorded negative (the machine's sign convention): the message says so
    let e = err(&records(&[-0.1, -0.2, -0.3], &[1.0, 1.0, 1.0], &[None; 3]), &off());
    assert!(
        e.contains("the opening is ≤ 0 in 3 of 3 rows")
            && e.contains("negate")
            && e.contains("[record] table")
            && e.contains("e.g. opening=-displacement_mm)"),
        "{e}"
    );
    let (d, p, a) = dcb(40, 0.25);
    let shift = CleaningOptions {
        toe: Some(ToeMode::Shift(5.0)),
        ..off()
    };
    let e = err(&records(&d, &p, &a), &shift);
    assert!(
        e.contains("toe shift of 5 mm") && e.contains("peak load") && e.contains("line 18"),
        "{e}"
    );
    // a negative shift adds opening: a preload's 0.2 mm is taken, more than half of the
    // 4 mm to the peak is refused
    let back = |v: f64| CleaningOptions {
        toe: Some(ToeMode::Shift(v)),
        ..off()
    };
    let e = err(&records(&d, &p, &a), &back(-2.5));
    assert!(e.contains("adds 2.5 mm") && e.contains("(4 mm at line 18)"), "{e}");
    let (cleaned, _) = clean_records(&records(&d, &p, &a), &back(-0.2)).unwrap();
    // the zero-load first row goes as before the load starts
    assert!(
        (cleaned.opening[0] - (d[1] + 0.2)).abs() < 1e-12,
        "{:?}",
        &cleaned.opening[..3]
    );
}

#[test]
fn a_negative_load_a_cut_last_line_and_rows_out_of_order_are_named() {
    let (d, p, a) = dcb(40, 0.25);
    // the machine's sign convention: refused with the map's negation, not read as |F|
    let negative: Vec<f64> = p.iter().map(|f| -f).collect();
    let e = err(&records(&d, &negative, &a), &off());
    assert!(
        e.contains("the load is < 0 in 39 of 40 rows")
            && e.contains("-100 N at line 18")
            && e.contains("e.g. load=-load_N)"),
        "{e}"
    );
    // a last line cut while written (74.3 N → 6 N): the final break, not a point of the curve
    let mut cut = p.clone();
    cut[39] = 6.0;
    let (cleaned, receipt) = clean_records(&records(&d, &cut, &a), &off()).unwrap();
    assert_eq!(cleaned.opening.last(), Some(&d[38]));
    assert_eq!(receipt.after_break.map(|r| r.rows), Some(1));
    // a fall to more than half the load before at the end stays
    let mut two = p.clone();
    (two[38], two[39]) = (0.45 * p[37], 0.2 * p[37]);
    let (cleaned, receipt) = clean_records(&records(&d, &two, &a), &off()).unwrap();
    assert_eq!(cleaned.opening.last(), Some(&d[37]), "a break over two rows");
    assert_eq!(receipt.after_break.map(|r| r.rows), Some(2));
    let mut lower = p.clone();
    lower[39] = 0.55 * p[38];
    let (kept, _) = clean_records(&records(&d, &lower, &a), &off()).unwrap();
    assert_eq!(kept.opening.last(), Some(&d[39]));
    // rows in reverse order: most step back, and two would remain
    let rev = |v: &[f64]| v.iter().rev().copied().collect::<Vec<f64>>();
    let back: Vec<Option<f64>> = a.iter().rev().copied().collect();
    let e = err(&records(&rev(&d), &rev(&p), &back), &off());
    assert!(
        e.contains("rows step back in the opening") && e.contains("sort the file by its time"),
        "{e}"
    );
}

#[test]
fn a_crack_decrease_beyond_the_tolerance_names_the_line_and_both_values() {
    let d: Vec<f64> = (1..=32).map(|j| j as f64 * 0.1).collect();
    let p: Vec<f64> = d.iter().map(|x| 10.0 * x).collect();
    let mut a: Vec<Option<f64>> = (0..32).map(|j| Some(40.0 + 0.1 * j as f64)).collect();
    a[30] = Some(35.0);
    let e = err(&records(&d, &p, &a), &off());
    assert!(
        e.contains("line 32") && e.contains("value 35") && e.contains("42.9 of line 31") && e.contains("1.0000 mm"),
        "{e}"
    );
    let mut jitter = a.clone();
    jitter[30] = Some(42.85);
    let tight = CleaningOptions {
        crack_tolerance: Some(0.01),
        ..off()
    };
    let e = err(&records(&d, &p, &jitter), &tight);
    assert!(e.contains("0.0100 mm") && e.contains("from the given"), "{e}");
}

#[test]
fn backward_steps_duplicates_and_loops_leave_the_envelope() {
    let d = [0.0, 1.0, 2.0, 1.5, 1.8, 2.0, 2.5, 2.5, 3.0, 2.9, 3.5];
    let p: Vec<f64> = d.iter().map(|x| 10.0 * x).collect();
    let (c, r) = clean(&records(&d, &p, &[None; 11]), &off());
    assert_eq!(c.opening, [0.0, 1.0, 2.0, 2.5, 3.0, 3.5]);
    assert_eq!(c.lines, [2, 3, 4, 8, 10, 12]);
    let spans: Vec<_> = r
        .backward_steps
        .iter()
        .map(|s| (s.rows, s.first_line, s.last_line))
        .collect();
    assert_eq!(spans, [(3, 5, 7), (1, 9, 9), (1, 11, 11)]);
    assert_eq!(
        (r.backward_steps[0].opening_min_mm, r.backward_steps[0].opening_max_mm),
        (1.5, 2.0)
    );
    assert_eq!((r.rows_in, r.rows_out, r.rows_removed()), (11, 6, 5));
    assert!(r.after_last_opening_maximum.is_none() && !r.is_empty());
    assert!(
        r.summary()
            .contains("5 backward-step rows in 3 runs (1.5000–2.9000 mm)"),
        "{}",
        r.summary()
    );
}

#[test]
fn the_ends_of_the_test_are_trimmed() {
    // Slack (P ≤ 1 % of the peak), loading, a break below 5 % of the peak, then noise.
    let d = [0.0, 0.1, 0.2, 0.3, 1.0, 2.0, 3.0, 3.5, 3.4, 3.45, 3.6, 3.7];
    let p = [0.0, 0.5, 0.8, 2.0, 40.0, 80.0, 100.0, 60.0, 58.0, 59.0, 4.0, 0.0];
    let (c, r) = clean(&records(&d, &p, &[None; 12]), &off());
    assert_eq!(c.opening, [0.2, 0.3, 1.0, 2.0, 3.0, 3.5]);
    let lead = r.leading.unwrap();
    assert_eq!((lead.rows, lead.first_line, lead.last_line), (2, 2, 3));
    let brk = r.after_break.unwrap();
    assert_eq!((brk.rows, brk.first_line, brk.opening_max_mm), (2, 12, 3.7));
    let end = r.after_last_opening_maximum.unwrap();
    assert_eq!((end.rows, end.first_line, end.last_line), (2, 10, 11));
    assert!(r.backward_steps.is_empty());
    let s = r.summary();
    assert!(
        s.contains("s: 12 → 6 rows") && s.contains("before the load starts") && s.contains("final break"),
        "{s}"
    );
}

#[test]
fn crack_jitter_is_raised_to_the_running_maximum_within_the_scatter_tolerance() {
    let d = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5];
    let p = [10.0, 20.0, 30.0, 29.0, 28.0, 27.0, 26.0];
    let a = [40.0, 40.0, 40.5, 40.45, 40.6, 40.58, 41.0].map(Some);
    let (c, r) = clean(&records(&d, &p, &a), &off());
    assert_eq!(c.crack_length, [40.0, 40.0, 40.5, 40.5, 40.6, 40.6, 41.0].map(Some));
    let k = &r.crack;
    assert_eq!(
        (k.raised, k.largest_decrease_line, k.tolerance_from),
        (2, Some(5), "scatter")
    );
    assert!((k.largest_decrease_mm - 0.05).abs() < 1e-12);
    // Steps 0.5, 0.05, 0.15, 0.02, 0.42: s = 0.15, 20 s = 3 mm capped at the 1 mm ceiling.
    assert!((k.scatter_step_mm.unwrap() - 0.15).abs() < 1e-12 && k.tolerance_mm == 1.0);
    assert!(r.summary().contains("2 crack lengths raised"), "{}", r.summary());
    // A tracking resolution of 1 µm gives the 0.05 mm floor.
    let fine: Vec<Option<f64>> = (0..7).map(|j| Some(40.0 + 0.001 * j as f64)).collect();
    assert_eq!(clean(&records(&d, &p, &fine), &off()).1.crack.tolerance_mm, 0.05);
}

#[test]
fn a_crack_length_on_a_removed_row_is_carried_forward() {
    let d = [0.0, 1.0, 2.0, 1.5, 2.5];
    let p = [0.0, 10.0, 20.0, 15.0, 25.0];
    let (c, r) = clean(&records(&d, &p, &[Some(40.0), None, None, Some(40.5), None]), &off());
    assert_eq!(c.crack_length, [Some(40.0), None, None, Some(40.5)]);
    assert_eq!(r.crack.carried, 1);
    assert!(r.summary().contains("carried forward"));
}

/// A record with a soft toe: P = δ²/(4 s₀ C₀) below δ = 2 s₀, then δ = s₀ + C₀ P.
fn toe_record(s0: f64, c0: f64) -> TestRecords {
    let d: Vec<f64> = (0..80).map(|j| 0.05 * j as f64).collect();
    let p: Vec<f64> = (d.iter())
        .map(|&x| {
            if x < 2.0 * s0 {
                x * x / (4.0 * s0 * c0)
            } else {
                (x - s0) / c0
            }
        })
        .collect();
    records(&d, &p, &vec![Some(40.0); 80])
}

#[test]
fn the_toe_line_extrapolated_to_zero_load_is_the_new_origin() {
    let (s0, c0) = (0.3, 0.04);
    let raw = toe_record(s0, c0);
    let (c, r) = clean(&raw, &auto());
    let t = &r.toe;
    assert!((t.shift_mm - s0).abs() < 1e-9 && (t.compliance_mm_per_n.unwrap() - c0).abs() < 1e-12);
    assert!(t.r2.unwrap() > 1.0 - 1e-12 && t.note.is_none());
    assert_eq!((t.window_load_n, t.window_rows), ([9.125, 45.625], 29));
    // δ ≤ s₀ lie at or before the new origin: 4 rows as slack (P ≤ 1 % of the peak, all
    // but the last), then 3 by the toe shift.
    let lead = r.leading.unwrap();
    assert_eq!((lead.rows, lead.first_line, lead.last_line), (4, 2, 5));
    let gone = t.rows_removed.unwrap();
    assert_eq!((gone.rows, gone.first_line, gone.last_line), (3, 6, 8));
    assert!((c.opening[0] - 0.05).abs() < 1e-9 && (c.delta1[0] - 0.025).abs() < 1e-9);
    assert_eq!(c.load1[0], raw.load1[7]);
    assert!(
        r.summary().contains("toe shift 0.3000 mm (line C 0.04000 mm/N"),
        "{}",
        r.summary()
    );
    // A given shift is applied as given, the fit still reported.
    let given = CleaningOptions {
        toe: Some(ToeMode::Shift(0.1)),
        ..CleaningOptions::default()
    };
    let (c, r) = clean(&raw, &given);
    assert_eq!((r.toe.shift_mm, r.toe.rows_removed), (0.1, None));
    assert!((r.toe.fitted_shift_mm.unwrap() - s0).abs() < 1e-9);
    assert!((c.opening[0] - 0.1).abs() < 1e-12);
}

/// A record that stiffens before the peak, as the laminate DCB-01 does: δ = c_t·P (the toe,
/// c_t = 1.5 c₀) up to P₁ = 2 s₀/c₀ = 13.5 N, then δ = s₀ + c₀·P up to 30 N, then a
/// parabola to the peak 36.25 N at δ = 1.97 mm and down to 19 N; rows every 0.01 mm.
fn stiffening_record(s0: f64, c0: f64) -> TestRecords {
    let (ct, d2) = (1.5 * c0, s0 + 30.0 * c0);
    let d: Vec<f64> = (0..=280).map(|j| 0.01 * j as f64).collect();
    let p: Vec<f64> = (d.iter())
        .map(|&x| {
            if x <= 3.0 * s0 {
                x / ct
            } else if x <= d2 {
                (x - s0) / c0
            } else {
                30.0 + (x - d2) / c0 - 25.0 * (x - d2).powi(2)
            }
        })
        .collect();
    records(&d, &p, &vec![Some(40.0); d.len()])
}

fn steepest() -> CleaningOptions {
    CleaningOptions {
        toe: Some(ToeMode::Steepest),
        ..CleaningOptions::default()
    }
}

#[test]
fn the_steepest_toe_line_is_the_lowest_window_on_the_linear_part() {
    let (s0, c0) = (0.27, 0.04);
    let raw = stiffening_record(s0, c0);
    let peak = 36.25;
    // 10–50 % of the peak straddles the toe and the line: auto's line is neither
    let (_, r) = clean(&raw, &auto());
    assert!(
        (r.toe.compliance_mm_per_n.unwrap() / c0 - 1.0).abs() > 0.05,
        "{:?}",
        r.toe
    );
    let (c, r) = clean(&raw, &steepest());
    let t = &r.toe;
    // [0.35, 0.55]·P_max holds 4 rows of the toe; [0.40, 0.60] is the lowest on the line
    let [lo, hi] = t.initial_window.unwrap();
    assert!((lo - 0.40).abs() < 1e-12 && (hi - 0.60).abs() < 1e-12, "{t:?}");
    assert!((t.shift_mm - s0).abs() < 1e-9 && (t.compliance_mm_per_n.unwrap() - c0).abs() < 1e-12);
    assert!((t.window_load_n[0] - 0.4 * peak).abs() < 1e-9 && t.note.is_none());
    // every row before the window is the toe and is gone: the record starts on the line
    assert!(c.load1[0] >= 0.4 * peak && raw.load1[c.lines[0] - 3] < 0.4 * peak);
    for (&d, &p) in c.opening.iter().zip(&c.load1).take_while(|q| *q.1 <= 30.0) {
        assert!((d - c0 * p).abs() < 1e-12, "{d} {p}");
    }
    assert_eq!(c.initial_window, t.initial_window);
    // the checks that fit an initial line take the window: the plausibility check's line
    let (compliance, r2, _) =
        crate::reduction::record_initial_compliance(&c, crate::reduction::LoadingMode::ModeI).unwrap();
    assert!((compliance - c0).abs() < 1e-12 && r2 > 1.0 - 1e-12);
    // cleaning the cleaned record again keeps its window
    let (again, _) = clean(&c, &off());
    assert_eq!(again.initial_window, t.initial_window);
}

#[test]
fn a_record_linear_from_the_start_keeps_its_rows_under_the_steepest_toe() {
    // Every window of the line is as steep: the lowest, [0.05, 0.25], is taken, the shift
    // is round-off, and only the rows below 5 % of the peak go.
    let (d, p, a) = dcb(120, 0.05);
    let raw = records(&d, &p, &a);
    let (c, r) = clean(&raw, &steepest());
    let [lo, _] = r.toe.initial_window.unwrap();
    assert!((lo - 0.05).abs() < 1e-12, "{:?}", r.toe);
    assert_eq!(r.toe.shift_mm, 0.0);
    let peak = p.iter().copied().fold(0.0, f64::max);
    let below = (p.iter()).take_while(|&&q| q < 0.05 * peak).count();
    assert_eq!(
        c.len() + below,
        raw.len() - r.leading.map_or(0, |l| l.rows),
        "{:?}",
        r.toe
    );
    // too few rows for any window: reported, nothing changed
    let (c, r) = clean(
        &records(&[1.0, 2.0, 3.0, 4.0], &[40.0, 80.0, 100.0, 60.0], &[None; 4]),
        &steepest(),
    );
    assert_eq!((c.len(), r.toe.shift_mm, r.toe.initial_window), (4, 0.0, None));
    assert!(
        r.toe.note.as_deref().unwrap().contains("5 rows or more"),
        "{:?}",
        r.toe.note
    );
}

#[test]
fn auto_toe_without_a_window_is_reported_and_not_applied() {
    // Peak at the first row: no row below 50 % of it comes before.
    let d = [1.0, 2.0, 3.0, 4.0];
    let (c, r) = clean(&records(&d, &[100.0, 80.0, 70.0, 60.0], &[None; 4]), &auto());
    assert_eq!(c.opening, d);
    assert_eq!(r.toe.shift_mm, 0.0);
    let note = r.toe.note.as_deref().unwrap();
    assert!(note.contains("0 row(s)") && note.contains("at least 3"), "{note}");
    assert!(r.summary().contains("toe not compensated"), "{}", r.summary());
}

#[test]
fn the_receipt_serializes_for_a_json_report() {
    let (_, r) = clean(&toe_record(0.3, 0.04), &auto());
    let v = serde_json::to_value(&r).unwrap();
    assert_eq!(v["toe"]["mode"], "auto");
    assert_eq!(v["toe"]["rows_removed"]["rows"], 3);
    assert_eq!(v["crack"]["tolerance_from"], "scatter");
    assert!(v["backward_steps"].as_array().unwrap().is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// A record without a defect passes unchanged with an empty receipt (toe auto: the
    /// line through the origin gives a round-off shift, which is not applied).
    #[test]
    fn a_clean_record_passes_unchanged(n in 20usize..200, step in 0.05f64..0.5) {
        let (d, p, a) = dcb(n, step);
        let raw = records(&d, &p, &a);
        for o in [auto(), off()] {
            let (c, r) = clean(&raw, &o);
            prop_assert_eq!(&c, &raw);
            prop_assert!(r.is_empty(), "{}", r.summary());
            prop_assert!(r.summary().ends_with("nothing removed or changed"));
        }
    }

    /// Random walks with backward steps and crack jitter: the cleaned opening is strictly
    /// increasing, every kept row is an input row, and every removed row is counted.
    #[test]
    fn the_cleaned_opening_is_strictly_increasing(
        steps in prop::collection::vec((-0.3f64..1.0, -0.02f64..0.2), 5..120),
    ) {
        let (mut d, mut a) = (vec![0.0], vec![Some(40.0)]);
        for (dd, da) in &steps {
            d.push(d.last().unwrap() + dd);
            a.push(Some(a.last().unwrap().unwrap() + da));
        }
        let p: Vec<f64> = d.iter().map(|x| 1.0 + x.abs()).collect();
        let raw = records(&d, &p, &a);
        let o = CleaningOptions { break_fraction: 0.0, lead_fraction: 0.0, ..off() };
        if let Ok((c, r)) = clean_records(&raw, &o) {
            prop_assert!(c.opening.windows(2).all(|w| w[1] > w[0]));
            prop_assert!(c.lines.iter().zip(&c.opening).all(|(l, x)| raw.opening[l - 2] == *x));
            let spans: usize = r.backward_steps.iter().chain(&r.after_last_opening_maximum).map(|s| s.rows).sum();
            prop_assert_eq!(r.rows_removed(), spans);
            c.validate().unwrap();
        }
    }
}

/// A DCB record with stick–slip (module doc of `spikes`): the crack jumps 2 mm whenever
/// P reaches K/a (constant G), at a fixed opening (from 0.06 mm, past the leading rule), so the load drops by 14 % and stays
/// down while the arms reload; compliance C = c a³ (40 mm/N·10⁻³ at a = 40 mm).
fn sawtooth() -> TestRecords {
    let (c, k) = (6.25e-7, 4000.0);
    let (mut a, mut d, mut p, mut cracks) = (40.0, Vec::new(), Vec::new(), Vec::new());
    for j in 0..600 {
        let x = 0.02 * (j + 3) as f64;
        while x / (c * a * a * a) > k / a {
            a += 2.0;
        }
        d.push(x);
        p.push(x / (c * a * a * a));
        cracks.push(Some(a));
    }
    records(&d, &p, &cracks)
}

#[test]
fn a_typo_and_a_negative_sample_are_the_only_spikes_of_a_sawtooth_record() {
    let smooth = sawtooth();
    let drops = (smooth.load1.windows(2)).filter(|w| w[1] < 0.95 * w[0]).count();
    assert!(drops >= 5, "{drops} load drops: the record must have stick–slip");
    let mut bad = smooth.clone();
    bad.load1[130] *= 10.0;
    bad.load2[130] *= 10.0;
    bad.load1[400] = -5.0;
    bad.load2[400] = -5.0;
    let (want, plain) = clean(&smooth, &off());
    assert!(plain.spikes.is_empty() && plain.is_empty(), "{}", plain.summary());
    let (got, receipt) = clean(&bad, &off());
    let lines: Vec<usize> = receipt.spikes.iter().map(|s| s.line).collect();
    assert_eq!(lines, [bad.lines[130], bad.lines[400]], "{}", receipt.summary());
    let s = &receipt.spikes[0];
    assert_eq!((s.column.as_str(), s.value), ("load_N", bad.load1[130]));
    assert!((s.expected / smooth.load1[130] - 1.0).abs() < 0.01, "{s:?}");
    assert!(
        receipt
            .summary()
            .contains("2 single-sample spikes removed: line 132 load_N"),
        "{}",
        receipt.summary()
    );
    // the peak and every other row are those of the record without the two samples
    assert_eq!(receipt.peak_load_n, plain.peak_load_n);
    assert_eq!(got.len(), want.len() - 2);
    let kept = |r: &TestRecords| -> Vec<(usize, f64)> {
        (r.lines.iter().zip(&r.load1))
            .filter(|(l, _)| ![132, 402].contains(*l))
            .map(|(l, p)| (*l, *p))
            .collect()
    };
    assert_eq!(kept(&got), kept(&want));
}

#[test]
fn an_opening_typo_is_a_spike_and_does_not_end_the_envelope() {
    let mut bad = sawtooth();
    bad.opening[200] *= 10.0;
    let (got, receipt) = clean(&bad, &off());
    assert_eq!(receipt.spikes.len(), 1, "{}", receipt.summary());
    assert_eq!(receipt.spikes[0].column, "displacement_mm");
    assert!(receipt.backward_steps.is_empty() && receipt.after_last_opening_maximum.is_none());
    assert_eq!(got.len(), bad.len() - 1);
}
