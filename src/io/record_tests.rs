//! Tests of the record reader: the fixed names (the tests of the former polars reader,
//! unchanged), then the text layer and the column map through whole files.
use super::*;
use crate::io::ColumnMap;
use crate::reduction::ToeMode;

/// Writes `text` to a temporary file, reads it with `format`, and removes the file (tests
/// leave nothing behind).
fn read_tmp_with(name: &str, text: &str, format: &RecordFormat) -> Result<Vec<SpecimenRecord>, IoError> {
    // one folder per call: tests run in parallel threads and may reuse a file name
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("czm-fit-exp-{}-{call}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let out = read_experiment_with(&p, format);
    let _ = std::fs::remove_file(&p);
    let _ = std::fs::remove_dir(&dir);
    out
}

fn read_tmp(name: &str, text: &str) -> Result<Vec<SpecimenRecord>, IoError> {
    read_tmp_with(name, text, &RecordFormat::default())
}

fn err(name: &str, text: &str) -> String {
    read_tmp(name, text).unwrap_err().to_string()
}

fn mapped(map: &str) -> RecordFormat {
    RecordFormat::with_columns(map.parse::<ColumnMap>().unwrap())
}

fn map_err(name: &str, text: &str, map: &str) -> String {
    read_tmp_with(name, text, &mapped(map)).unwrap_err().to_string()
}

const HARTLEN: &str = "opening=Disp,load=Force,crack=CrackExt";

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
    // a finite value beyond any measurement (10¹² in mm, N or s): named with its line
    let e = err(
        "h.csv",
        "displacement_mm,load_N,crack_length_mm\n0.1,1,5\n0.2,1e300,5\n",
    );
    assert!(
        e.contains("line 3") && e.contains("load_N") && e.contains("1e300") && e.contains("beyond any measurement"),
        "{e}"
    );
    let e = err("o.csv", "displacement_mm,load_N,crack_length_mm\n-2e12,1,5\n");
    assert!(e.contains("line 2") && e.contains("displacement_mm"), "{e}");
    let e = err("c.csv", "displacement_mm,load_N,crack_length_mm\n0.1,1,5e13\n");
    assert!(e.contains("crack_length_mm") && e.contains("beyond"), "{e}");
    // the bound holds after the unit: 1e9 kN is 1e12 N, still a value; 2e9 kN is not
    let f = mapped("opening=displacement_mm,load=load_N:kN,crack=a");
    let ok = read_tmp_with("k.csv", "displacement_mm,load_N,a\n0.1,1e9,5\n", &f);
    assert!(ok.is_ok(), "{ok:?}");
    let e = read_tmp_with("k2.csv", "displacement_mm,load_N,a\n0.1,2e9,5\n", &f)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2e12") && e.contains("beyond"), "{e}");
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

#[test]
fn missing_files_and_empty_files_are_named() {
    let e = read_experiment(Path::new("/nonexistent/x.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("x.csv") && e.contains("cannot read"), "{e}");
    assert!(err("c.csv", "# only a comment\n\n").contains("no records"));
}

#[test]
fn malformed_lines_name_file_and_line() {
    let e = err("q.csv", "displacement_mm,load_N,crack_length_mm\n0.1,\"1,5\n");
    assert!(e.contains("q.csv, line 2") && e.contains("not closed"), "{e}");
    let e = err("w.csv", "displacement_mm,load_N,crack_length_mm\r\n0.1,1,5,7\r\n");
    assert!(
        e.contains("w.csv, line 2") && e.contains("4 cells") && e.contains("3 columns"),
        "{e}"
    );
    let e = err("d.csv", "displacement_mm;load_N;crack_length_mm\n0,1;1;5\n0.2;2;5\n");
    assert!(e.contains("line 3") && e.contains("decimal point in a file"), "{e}");
    let e = err("i.csv", "displacement_mm,load_N,crack_length_mm\n0.1,1,inf\n");
    assert!(e.contains("crack_length_mm") && e.contains("infinity"), "{e}");
    let e = err("s.csv", "specimen,displacement_mm,load_N,crack_length_mm\n,0.1,1,5\n");
    assert!(e.contains("column specimen") && e.contains("missing value"), "{e}");
}

#[test]
fn a_map_names_its_own_columns_in_errors() {
    let text = "Time,Disp,Force,CrackExt\n1,0.1,2,40\n2,0.2,x,40\n";
    let e = map_err("m.csv", text, HARTLEN);
    assert!(
        e.contains("m.csv, line 3, column Force") && e.contains("not a number"),
        "{e}"
    );
    let e = map_err("m2.csv", "Time,Disp,Force\n1,0.1,2\n", HARTLEN);
    assert!(
        e.contains("missing column 'CrackExt'") && e.contains("Time,Disp,Force"),
        "{e}"
    );
    let e = map_err("m3.csv", "Time,Disp,Force\n1,0.1,2\n", "opening=Disp,load=Force");
    assert!(e.contains("m3.csv") && e.contains("crack=COLUMN"), "{e}");
    let e = map_err("m4.csv", "Time,Disp,Force,CrackExt\n1,0.1,nan,40\n", HARTLEN);
    assert!(e.contains("column Force") && e.contains("NaN"), "{e}");
    let e = map_err(
        "m5.csv",
        "Time,Disp,Force,CrackExt\nx,0.1,1,40\n",
        &format!("{HARTLEN},time=Time:s"),
    );
    assert!(e.contains("column Time") && e.contains("not a number"), "{e}");
}

#[test]
fn raw_machine_text_is_read_with_a_map_and_units() {
    let text = "\u{feff}# exported by the machine\r\n\r\n \"Time\" ; Disp ;Force;CrackExt;load_kN;G_I;\r\n\
                0,5;0,004;0,1;NaN;junk;;\r\n# pause\r\n1,5;0,008;0,2;;1e9;0,1;\r\n2;0,01;0,25;41,5;;x;\r\n\r\n\r\n";
    let f = mapped("opening=Disp:in,load=Force:kN,crack=CrackExt:cm,time=Time:min");
    let exps = read_tmp_with("raw.csv", text, &f).unwrap();
    let s = &exps[0];
    let r = &s.records;
    assert_eq!(r.lines, [4, 6, 7]);
    assert_eq!(r.opening, [0.004 * 25.4, 0.008 * 25.4, 0.01 * 25.4]);
    assert_eq!(r.delta1[2], 0.5 * 0.01 * 25.4);
    assert_eq!(r.load1, [100.0, 200.0, 250.0]);
    assert_eq!(r.load1, r.load2);
    assert_eq!(r.crack_length, [None, None, Some(415.0)]);
    assert_eq!(s.time_s, Some(vec![30.0, 90.0, 120.0]));
    assert_eq!(
        (r.columns.opening.as_str(), r.columns.crack_length.as_str()),
        ("Disp", "CrackExt")
    );
    let names: Vec<&str> = s.extra.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["load_kN", "G_I"]);
    assert_eq!(s.extra[0].values, [Some("junk".into()), Some("1e9".into()), None]);
    assert_eq!(s.extra[1].values, [None, Some("0,1".into()), Some("x".into())]);
}

#[test]
fn a_negated_column_and_the_time_order_of_the_rows() {
    // a machine that records the load negative in tension: '-' in the map negates it
    let text = "t,d,F,a\n0,0.1,-10,40\n1,0.2,-20,40\n2,0.3,-30,40\n";
    let exps = read_tmp_with("neg.csv", text, &mapped("opening=d,load=-F:kN,crack=a,time=t")).unwrap();
    assert_eq!(exps[0].records.load1, [10_000.0, 20_000.0, 30_000.0]);
    // rows out of time order are refused, naming both lines
    let text = "t,d,F,a\n0,0.1,10,40\n2,0.3,30,40\n1,0.2,20,40\n";
    let e = map_err("shuffled.csv", text, "opening=d,load=F,crack=a,time=t");
    assert!(
        e.contains("line 4, column t") && e.contains("decreases from 2 s at line 3") && e.contains("sort the file"),
        "{e}"
    );
    // within a specimen: two specimens each in time order pass
    let text = "id,t,d,F,a\na,0,0.1,10,40\na,1,0.2,20,40\nb,0,0.1,11,40\nb,1,0.2,21,40\n";
    let two = read_tmp_with("two.csv", text, &mapped("opening=d,load=F,crack=a,time=t,specimen=id"));
    assert_eq!(two.unwrap().len(), 2);
}

#[test]
fn tabs_quotes_mixed_mode_and_specimens_with_a_map() {
    let text = "id\td1\td2\tf1\tf2\n\"A\"\t0.2\t-0.1\t10\t4\nB\t0.4\t-0.2\t20\t8\n";
    let f = RecordFormat {
        delimiter: Some(crate::io::Delimiter::Tab),
        ..mapped("delta1=d1,delta2=d2,load1=f1,load2=f2:N,specimen=id")
    };
    let dir = std::env::temp_dir().join(format!("czm-fit-tab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("t.tsv");
    std::fs::write(&p, text).unwrap();
    let exps = read_curve_records_with(&p, &f).unwrap();
    let curve = read_load_curve_with(&p, &f).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(exps.len(), 2);
    assert_eq!(exps[0].records.specimen, "t:A");
    assert!((exps[1].records.opening[0] - 0.2).abs() < 1e-15);
    assert_eq!((exps[1].records.load1[0], exps[1].records.load2[0]), (20.0, 8.0));
    assert_eq!(exps[0].records.crack_length, [None]);
    assert_eq!(exps[0].records.columns.opening, "d1+d2");
    assert_eq!(curve.len(), 1);
    assert!(exps[0].extra.is_empty() && exps[0].time_s.is_none());
}

#[test]
fn default_names_accept_nan_crack_and_decimal_commas() {
    let text = "displacement_mm;load_N;crack_length_mm\n0,1;1;nan\n0,2;2;NaN\n0,3;3;\n0,4;4;50,5\n";
    let r = &read_tmp("c.csv", text).unwrap()[0].records;
    assert_eq!(r.crack_length, [None, None, None, Some(50.5)]);
    assert_eq!(r.opening, [0.1, 0.2, 0.3, 0.4]);
    let r = &read_tmp("t.csv", "displacement_mm,load_N,crack_length_mm,\n0.1,1,5,\n0.2,2,5\n").unwrap()[0];
    assert_eq!(r.records.lines, [2, 3]);
    assert!(r.extra.is_empty());
}

#[test]
fn cleaned_keeps_extras_and_time_of_the_rows_that_remain() {
    let text = "T,D,F,A,note\n0,0,0,40,a\n1,0.1,1,40,b\n2,0.2,2,40,c\n3,0.15,1.5,40,d\n4,0.3,3,40,e\n5,0.4,2.5,41,f\n";
    let s = read_tmp_with("k.csv", text, &mapped("opening=D,load=F,crack=A,time=T"))
        .unwrap()
        .remove(0);
    let options = CleaningOptions {
        toe: Some(ToeMode::Off),
        ..CleaningOptions::default()
    };
    let (c, receipt) = s.cleaned(&options).unwrap();
    assert_eq!(c.records.lines, [2, 3, 4, 6, 7]);
    assert_eq!(c.time_s, Some(vec![0.0, 1.0, 2.0, 4.0, 5.0]));
    let notes: Vec<_> = c.extra[0].values.iter().map(|v| v.as_deref().unwrap_or("")).collect();
    assert_eq!(notes, ["a", "b", "c", "e", "f"]);
    assert_eq!(receipt.backward_steps.len(), 1);
    assert_eq!(receipt.backward_steps[0].first_line, 5);
}

/// 1 M rows of 5 numeric columns, read with a map (`cargo test --release -- --ignored
/// million --nocapture`); prints the time, asserts no time.
#[test]
#[ignore]
fn million_rows_read_in_linear_time() {
    use std::fmt::Write;
    let n = 1_000_000;
    let mut text = String::with_capacity(60 * n);
    text.push_str("Time,Disp,Force,CrackExt,G_I\r\n");
    for i in 0..n {
        let x = i as f64 * 1e-5;
        let _ = write!(
            text,
            "{:.3},{:.6},{:.4},{:.4},{:.5}\r\n",
            0.1 * i as f64,
            x,
            100.0 * x.sin(),
            40.0 + x,
            0.9 * x
        );
    }
    let dir = std::env::temp_dir().join(format!("czm-fit-million-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("million.csv");
    std::fs::write(&p, &text).unwrap();
    let f = mapped(&format!("{HARTLEN},time=Time"));
    let start = std::time::Instant::now();
    let r = read_experiment_with(&p, &f);
    let t = start.elapsed();
    let _ = std::fs::remove_dir_all(&dir);
    let r = r.unwrap();
    eprintln!(
        "{n} rows × 5 columns ({:.1} MB): read in {:.3} s",
        text.len() as f64 / 1e6,
        t.as_secs_f64()
    );
    assert_eq!(r[0].records.len(), n);
}

#[test]
fn a_machine_preamble_is_skipped_and_a_row_of_units_is_read() {
    let data = "0,0,40\n0.5,10,40\n1.0,20,40.5\n";
    // a Bluehill-like preamble (with its own separator and a blank line), then the header and
    // a row of units: the load's unit, which the map leaves unstated, comes from the row
    let text = format!("Sample ID,DCB-01\nWidth (mm);25\n\nDisp,Force,CrackExt\n(mm),[kN],mm\n{data}");
    let r = read_tmp_with("bluehill.csv", &text, &mapped(HARTLEN)).unwrap();
    let rec = &r[0].records;
    assert_eq!(rec.load1, vec![0.0, 10_000.0, 20_000.0]);
    assert_eq!(rec.opening, vec![0.0, 0.5, 1.0]);
    assert_eq!(rec.lines, vec![6, 7, 8], "lines count the preamble and the units");
    // a stated unit that the row confirms, and a negated column keeping its sign
    let f = mapped("opening=Disp:mm,load=-Force,crack=CrackExt");
    let r = read_tmp_with("neg.csv", &format!("Disp,Force,CrackExt\n(mm),(N),(mm)\n{data}"), &f).unwrap();
    assert_eq!(r[0].records.load1, vec![0.0, -10.0, -20.0]);
    // the fixed names with a row of units that agrees
    let r = read_tmp(
        "fixed.csv",
        "displacement_mm,load_N,crack_length_mm\nmm,N,mm\n0,0,40\n1,5,40\n",
    )
    .unwrap();
    assert_eq!(r[0].records.load1, vec![0.0, 5.0]);
    // a row of units that contradicts the map or the name, or holds no unit of the column's
    let e = map_err(
        "kn.csv",
        &format!("Disp,Force,CrackExt\nmm,kN,mm\n{data}"),
        "opening=Disp,load=Force:N,crack=CrackExt",
    );
    assert!(
        e.contains("line 2") && e.contains("says kN, the column map says N"),
        "{e}"
    );
    let e = err(
        "name.csv",
        "displacement_mm,load_N,crack_length_mm\n(mm),(kN),(mm)\n0,0,40\n",
    );
    assert!(e.contains("says kN, the column's name says N"), "{e}");
    let e = map_err(
        "furlong.csv",
        &format!("Disp,Force,CrackExt\nmm,furlong,mm\n{data}"),
        HARTLEN,
    );
    assert!(
        e.contains("'furlong'") && e.contains("not a unit of force (allowed: N, kN, lbf)"),
        "{e}"
    );
    let e = map_err("dim.csv", &format!("Disp,Force,CrackExt\nN,N,mm\n{data}"), HARTLEN);
    assert!(e.contains("column Disp") && e.contains("not a unit of length"), "{e}");
    // a preamble without the columns anywhere before the data: the first line's error
    let e = map_err("nohead.csv", &format!("Sample ID,DCB-01\nA,B,C\n{data}"), HARTLEN);
    assert!(
        e.contains("missing column 'Disp' (columns found: Sample ID,DCB-01)"),
        "{e}"
    );
    // the search stops at the data: a header written after rows of numbers is not taken
    let e = map_err(
        "late.csv",
        &format!("Title\n1,2,3\nDisp,Force,CrackExt\n{data}"),
        HARTLEN,
    );
    assert!(e.contains("columns found: Title"), "{e}");
    // a first data row that is a number row is read as data, not as units
    let r = read_tmp_with("plain.csv", &format!("Disp,Force,CrackExt\n{data}"), &mapped(HARTLEN)).unwrap();
    assert_eq!(r[0].records.load1, vec![0.0, 10.0, 20.0]);
}

#[test]
fn a_last_line_cut_before_a_column_is_named_as_cut() {
    let cut = "Disp,Force,CrackExt\n0,0,40\n0.5,10,40\n1.0,\n\n";
    let e = map_err("cut.csv", cut, HARTLEN);
    assert!(
        e.contains("line 4")
            && e.contains("column Force")
            && e.contains("the file's last line ends before this column"),
        "{e}"
    );
    // a missing value inside the file is only that
    let inside = "Disp,Force,CrackExt\n0,0,40\n0.5,,40\n1.0,20,40\n";
    let e = map_err("inside.csv", inside, HARTLEN);
    assert!(e.contains("missing value") && !e.contains("last line"), "{e}");
}
