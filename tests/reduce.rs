//! Integration tests of `czm-fit reduce` (§3.2, Eqs. 3.1–3.4, 6.1 of Tsai et al. 2014).
//!
//! Error paths first (each names file, line and column), then beam-theory records with a
//! known answer (≤ 1e-9), then the synthetic FE reference curves in `tests/fixtures/`
//! (independent plane-strain cohesive model, known G_c; within 3 %). The command itself is
//! tested in `reduce/cli.rs`.
use std::path::{Path, PathBuf};

use czm_fit::io::{read_experiment, ReduceConfig};
use czm_fit::reduction::{
    mixity_deg, partition, reduce_specimen, Beam, CleaningOptions, GiMethod, Mode, ReductionOptions,
};
use czm_fit::workflow::reduce_files;

mod common;
use common::scratch;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

fn paper_config() -> ReduceConfig {
    let mut c = ReduceConfig::new(25.4, 12.7, 70_000.0);
    c.poisson_ratio = Some(0.33);
    c.plane_strain = true;
    c
}

/// Mode I beam-theory records at G and Δ for the paper beam, as CSV text.
fn cbt_csv(g: f64, delta: f64) -> String {
    let beam = paper_config().beam().unwrap();
    let mut s = String::from("displacement_mm,load_N,crack_length_mm\n0,0,50\n");
    for i in 0..40 {
        let a = 50.0 + 2.0 * i as f64;
        let f = (g * beam.width * beam.modulus * beam.inertia()).sqrt() / (a + delta);
        s += &format!("{:.17e},{:.17e},{a}\n", beam.compliance(a, delta) * f, f);
    }
    s
}

/// Reduces `text` written to a file and returns the error message.
fn reduce_err(name: &str, text: &str) -> String {
    let dir = scratch(name);
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    reduce_files(&[p], &paper_config(), &CleaningOptions::default())
        .unwrap_err()
        .to_string()
}

fn assert_names(e: &str, parts: &[&str]) {
    for p in parts {
        assert!(e.contains(p), "'{p}' not in: {e}");
    }
}

#[test]
fn negative_crack_length_is_an_error_with_file_line_column() {
    let e = reduce_err("neg.csv", &cbt_csv(0.4, 10.0).replacen("\n0,0,50\n", "\n0,0,-50\n", 1));
    assert_names(&e, &["neg.csv", "line 2", "crack_length_mm", "≥ 0"]);
}

#[test]
fn decreasing_crack_length_is_an_error_with_file_line_column() {
    let text = cbt_csv(0.4, 10.0);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[10] = lines[10].rsplit_once(',').map(|(h, _)| format!("{h},51")).unwrap();
    let e = reduce_err("dec.csv", &(lines.join("\n") + "\n"));
    // more than the crack tolerance below the running maximum: not jitter, refused
    assert_names(&e, &["dec.csv", "line 11", "crack_length_mm", "running maximum"]);
}

#[test]
fn zero_load_is_an_error_with_file_line_column() {
    let e = reduce_err(
        "zero.csv",
        "displacement_mm,load_N,crack_length_mm\n0.1,1,50\n0.2,0,51\n0.3,2,52\n",
    );
    // before the peak (after it, the cleaning takes a zero load for the final break)
    assert_names(&e, &["zero.csv", "line 3", "load_N", "non-zero load"]);
}

#[test]
fn nan_is_an_error_except_as_an_unmeasured_crack_length() {
    let e = reduce_err(
        "nan.csv",
        "displacement_mm,load_N,crack_length_mm\n0.1,1,50\nNaN,2,51\n",
    );
    assert_names(&e, &["nan.csv", "line 3", "displacement_mm", "NaN"]);
    // A NaN crack length means "not measured" (as an empty cell does), not an error.
    let dir = scratch("nan2");
    let p = dir.join("nan2.csv");
    std::fs::write(
        &p,
        "delta1_mm,delta2_mm,load1_N,load2_N,crack_length_mm\n0.1,0.1,1,1,nan\n0.2,0.2,2,2,80\n",
    )
    .unwrap();
    assert_eq!(read_experiment(&p).unwrap()[0].records.crack_length, [None, Some(80.0)]);
}

#[test]
fn missing_column_is_an_error_naming_it() {
    let e = reduce_err("miss.csv", "displacement_mm,crack_length_mm\n0.1,50\n");
    assert_names(&e, &["miss.csv", "missing column 'load_N'"]);
    let e = reduce_err("miss2.csv", "delta1_mm,delta2_mm,load1_N,load2_N\n0.1,0.1,1,1\n");
    assert_names(&e, &["miss2.csv", "missing column 'crack_length_mm'"]);
}

#[test]
fn unknown_unit_is_an_error_naming_file_and_column() {
    let e = reduce_err("unit.csv", "displacement_mm,load_kN,crack_length_mm\n0.1,1,50\n");
    assert_names(&e, &["unit.csv", "load_kN", "load_N"]);
}

/// The same file twice (also under another spelling of its path) would pool one specimen
/// as two: refused, naming the file.
#[test]
fn a_file_given_twice_is_refused() {
    let dir = scratch("twice");
    let p = dir.join("twice.csv");
    std::fs::write(&p, cbt_csv(0.45, 20.0)).unwrap();
    let again = dir.join(".").join("twice.csv");
    let e = reduce_files(&[p.clone(), again], &paper_config(), &CleaningOptions::default())
        .unwrap_err()
        .to_string();
    assert_names(&e, &["twice.csv", "given twice"]);
    assert!(reduce_files(&[p], &paper_config(), &CleaningOptions::default()).is_ok());
}

#[test]
fn fewer_than_three_points_for_the_delta_fit_is_an_error() {
    let e = reduce_err(
        "few.csv",
        "displacement_mm,load_N,crack_length_mm\n0.1,10,50\n0.2,15,51\n0.3,14,52\n0.4,13,\n",
    );
    assert_names(
        &e,
        &["few.csv", "2 propagation record", "crack_length_mm", "at least 3"],
    );
}

/// A record whose loads are in kN (read as N) or whose openings are in inches has a
/// compliance 1000 or 1/25.4 times the specimen's: `reduce` refuses it as the fit's check does,
/// naming ρ and the likely unit, and reduces it with `--skip-plausibility` (then a warning); the
/// record itself passes.
#[test]
fn a_record_in_the_wrong_units_is_refused_naming_the_likely_unit() {
    let dir = scratch("units");
    let scaled = |name: &str, opening: f64, load: f64| {
        let csv = cbt_csv(0.4663, 11.857);
        let mut lines = csv.lines();
        let mut text = format!("{}\n", lines.next().unwrap());
        for l in lines {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            text += &format!("{:e},{:e},{}\n", v[0] * opening, v[1] * load, v[2]);
        }
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let job = |file: PathBuf, skip: bool| czm_fit::workflow::ReduceJob {
        files: vec![file],
        width_mm: Some(25.4),
        arm_thickness_mm: Some(12.7),
        modulus_mpa: Some(70_000.0),
        skip_plausibility: skip,
        ..Default::default()
    };
    assert!(czm_fit::workflow::reduce(&job(scaled("good.csv", 1.0, 1.0), false)).is_ok());
    for (name, opening, load, says) in [
        ("kn.csv", 1.0, 1e-3, "the load in kN read as N"),
        ("inches.csv", 1.0 / 25.4, 1.0, "the opening in inches read as mm"),
    ] {
        let file = scaled(name, opening, load);
        let e = czm_fit::workflow::reduce(&job(file.clone(), false))
            .unwrap_err()
            .to_string();
        assert_names(&e, &[name, "ρ = ", "allowed 0.4–6", says, "--skip-plausibility"]);
        let run = czm_fit::workflow::reduce(&job(file, true)).unwrap();
        assert!(run.implausible()[0].1.contains(says));
    }
}

/// A C^(1/3) line that meets C = 0 ahead of the load line (Δ < 0, which beam theory's root
/// rotation does not give) is reduced with a warning; Δ > 0 has none.
#[test]
fn two_records_of_one_name_an_appended_test_and_a_crack_extension_are_named() {
    let dir = scratch("record-warnings");
    let (one, other) = (dir.join("a").join("s.csv"), dir.join("b").join("s.csv"));
    for p in [&one, &other] {
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, cbt_csv(0.45, 20.0)).unwrap();
    }
    let e = reduce_files(&[one.clone(), other], &paper_config(), &CleaningOptions::default())
        .unwrap_err()
        .to_string();
    assert_names(&e, &["b/s.csv", "named s", "rename one"]);
    let clean = reduce_files(std::slice::from_ref(&one), &paper_config(), &CleaningOptions::default()).unwrap();
    assert!(clean.record_warnings.is_empty(), "{:?}", clean.record_warnings);
    // the same test appended after a break to zero load
    let text = cbt_csv(0.45, 20.0);
    let rows: Vec<&str> = text.lines().skip(1).collect();
    let appended = dir.join("appended.csv");
    std::fs::write(&appended, format!("{text}0.1,0,90\n{}\n", rows.join("\n"))).unwrap();
    let run = reduce_files(&[appended], &paper_config(), &CleaningOptions::default()).unwrap();
    assert!(
        run.record_warnings.len() == 1 && run.record_warnings[0].contains("a second test appended"),
        "{:?}",
        run.record_warnings
    );
    // a crack column holding a − a₀ (+ 0.5 mm: a crack length must be positive)
    let shifted: String = (text.lines().enumerate())
        .map(|(k, l)| match (k, l.rsplit_once(',')) {
            (0, _) | (_, None) => format!("{l}\n"),
            (_, Some((head, a))) => format!("{head},{}\n", a.parse::<f64>().unwrap() - 49.5),
        })
        .collect();
    let extension = dir.join("extension.csv");
    std::fs::write(&extension, shifted).unwrap();
    let run = reduce_files(&[extension], &paper_config(), &CleaningOptions::default()).unwrap();
    assert!(
        run.record_warnings
            .iter()
            .any(|w| w.contains("crack column starts at 0.5 mm") && w.contains("a − a₀")),
        "{:?}",
        run.record_warnings
    );
}

#[test]
fn a_negative_delta_is_reduced_with_a_warning() {
    let dir = scratch("negative-delta");
    let warned = |delta: f64| {
        let p = dir.join(format!("d{delta}.csv"));
        std::fs::write(&p, cbt_csv(0.4663, delta)).unwrap();
        let run = reduce_files(&[p], &paper_config(), &CleaningOptions::default()).unwrap();
        assert!(
            (run.reductions[0].delta - delta).abs() < 1e-6,
            "Δ = {}",
            run.reductions[0].delta
        );
        run.delta_warnings()
    };
    let w = warned(-4.5);
    assert!(w.len() == 1 && w[0].contains("Δ = -4.500 mm < 0"), "{w:?}");
    assert!(warned(11.857).is_empty());
}

#[test]
fn beam_theory_mode_i_records_give_back_delta_and_g() {
    let (g, delta) = (0.4663, 11.857);
    let dir = scratch("cbt");
    let p = dir.join("cbt.csv");
    std::fs::write(&p, cbt_csv(g, delta)).unwrap();
    for method in [GiMethod::Modulus, GiMethod::Compliance] {
        let mut cfg = paper_config();
        cfg.g_i_method = method;
        let run = reduce_files(std::slice::from_ref(&p), &cfg, &CleaningOptions::default()).unwrap();
        let r = &run.reductions[0];
        assert!((r.delta / delta - 1.0).abs() <= 1e-9, "Δ = {}", r.delta);
        assert!(
            (r.plateau_g_i.mean / g - 1.0).abs() <= 1e-9,
            "G = {}",
            r.plateau_g_i.mean
        );
        assert!(r.fit.unwrap().line.r2 > 1.0 - 1e-12);
        let pooled = run.summary.pooled.mode_i.as_ref().unwrap();
        assert!((pooled.g_ic_n_per_mm.unwrap() / g - 1.0).abs() <= 1e-9);
        assert!((pooled.delta_mm.unwrap() / delta - 1.0).abs() <= 1e-9);
    }
}

#[test]
fn beam_theory_mixed_records_partition_and_mixity_are_exact() {
    // Chosen F₁, F₂ at each crack length; δ₁ + δ₂ from the mode I compliance only.
    let beam = Beam::new(25.4, 12.7, 70_000.0).unwrap();
    let delta = 9.5;
    let mut s = String::from("delta1_mm,delta2_mm,load1_N,load2_N,crack_length_mm\n0,0,0,0,80\n");
    let mut expected = Vec::new();
    for i in 0..30 {
        let a = 80.0 + 1.5 * i as f64;
        let (f1, f2) = (900.0 - 2.0 * i as f64, 300.0 - 13.0 * i as f64);
        let (fi, fii) = partition(f1, f2);
        assert_eq!((fi, fii), ((f1 + f2) / 2.0, (f1 - f2) / 2.0));
        let opening = beam.compliance(a, delta) * fi;
        // Split the opening unevenly between the arms: only δ₁ + δ₂ matters.
        s += &format!(
            "{:.17e},{:.17e},{f1},{f2},{a}\n",
            0.8 * opening + 0.3,
            0.2 * opening - 0.3
        );
        let gi = fi * fi * (a + delta).powi(2) / (beam.width * beam.modulus * beam.inertia());
        let gii = 9.0 * fii * fii * (a + 0.42 * delta).powi(2) / (beam.modulus * beam.width.powi(2) * 12.7f64.powi(3));
        expected.push((a, fi, fii, gi, gii, (gii / gi).sqrt().atan().to_degrees()));
    }
    let dir = scratch("mixed");
    let p = dir.join("mixed.csv");
    std::fs::write(&p, s).unwrap();
    let exp = read_experiment(&p).unwrap().remove(0);
    let r = reduce_specimen(&exp.records, &beam, &ReductionOptions::default()).unwrap();
    assert_eq!(r.mode, Mode::Mixed);
    assert!((r.delta / delta - 1.0).abs() <= 1e-9, "Δ = {}", r.delta);
    for (p, e) in r.points.iter().skip(1).zip(&expected) {
        assert_eq!((p.a, p.f_i, p.f_ii), (e.0, e.1, e.2));
        assert!((p.g_i / e.3 - 1.0).abs() <= 1e-9 && (p.g_ii / e.4 - 1.0).abs() <= 1e-9);
        assert!((p.psi_deg - e.5).abs() <= 1e-9 * e.5);
        assert_eq!(p.psi_deg, mixity_deg(p.g_i, p.g_ii));
    }
}

/// Reduces a reference curve with E′ and returns (G_c recovered, Δ, R²).
fn reference(file: &str, cfg: &ReduceConfig) -> (f64, f64, f64) {
    let run = reduce_files(&[fixture(file)], cfg, &CleaningOptions::default()).unwrap();
    let s = &run.summary.specimens[0];
    assert_eq!(s.mode, "mode_i");
    assert_eq!(run.summary.modulus.used_mpa, cfg.modulus_used());
    (s.g_ic_n_per_mm.unwrap(), s.delta_mm, s.delta_r2.unwrap())
}

#[test]
fn paper_specimen_reference_recovers_g_ic_within_3_percent() {
    // Synthetic (independent plane-strain FE): B 25.4, h 12.7, E 70000, ν 0.33, G_c 0.4663.
    let mut modulus = paper_config();
    modulus.g_i_method = GiMethod::Modulus;
    let (g, delta, r2) = reference("paper_mode1_a50_reference.csv", &modulus);
    let err = g / 0.4663 - 1.0;
    eprintln!(
        "paper a50, Eq. 3.2 with E': G_c {g:.5} ({:+.2} %), Δ {delta:.3} mm, R² {r2:.7}",
        100.0 * err
    );
    assert!(err.abs() < 0.03 && r2 > 0.9999);
    let cfg = paper_config();
    assert_eq!(
        cfg.g_i_method,
        GiMethod::Compliance,
        "the default is the compliance form"
    );
    let (g, _, _) = reference("paper_mode1_a50_reference.csv", &cfg);
    eprintln!(
        "paper a50, compliance form: G_c {g:.5} ({:+.2} %)",
        100.0 * (g / 0.4663 - 1.0)
    );
    assert!((g / 0.4663 - 1.0).abs() < 0.03);
}

#[test]
fn pirondi_reference_recovers_g_ic_within_3_percent_with_the_compliance_form() {
    // Synthetic (independent plane-strain FE): B 25, h 10, E 70000, ν 0.3, G_c 0.55.
    let mut cfg = ReduceConfig::new(25.0, 10.0, 70_000.0);
    cfg.poisson_ratio = Some(0.3);
    cfg.plane_strain = true;
    cfg.g_i_method = GiMethod::Compliance;
    let (g, delta, r2) = reference("pirondi_reference.csv", &cfg);
    let err = g / 0.55 - 1.0;
    eprintln!(
        "Pirondi, compliance form: G_c {g:.5} ({:+.2} %), Δ {delta:.3} mm, R² {r2:.7}",
        100.0 * err
    );
    assert!(err.abs() < 0.03 && r2 > 0.9999);
    // Known limitation, pinned: Eq. 3.2 with E′ overestimates this case by about 9 %, because
    // its process zone (≈ 40 mm = 4 h) makes the C^(1/3) slope 3.6 % lower than beam
    // theory's (apparent modulus ≈ 1.12 E′). See docs/reduce.md.
    cfg.g_i_method = GiMethod::Modulus;
    let (g, _, _) = reference("pirondi_reference.csv", &cfg);
    eprintln!(
        "Pirondi, Eq. 3.2 with E': G_c {g:.5} ({:+.2} %)",
        100.0 * (g / 0.55 - 1.0)
    );
    assert!((0.08..0.10).contains(&(g / 0.55 - 1.0)));
}

#[test]
fn mixed_reference_lies_near_the_eq_6_1_locus() {
    // Synthetic R = −2 curve; the model's law has G_Ic 0.4663, G_IIc 1.897 (A.14).
    let mut cfg = paper_config();
    cfg.locus_g_ic_n_per_mm = Some(0.4663);
    cfg.locus_g_iic_n_per_mm = Some(1.897);
    let run = reduce_files(
        &[fixture("mixed_R-2_a80_reference.csv")],
        &cfg,
        &CleaningOptions::default(),
    )
    .unwrap();
    let s = &run.summary.specimens[0];
    assert_eq!(s.mode, "mixed");
    let l = run.summary.locus.as_ref().unwrap();
    eprintln!(
        "mixed R=-2: Δ {:.3} mm (R² {:.6}), Ψ {:.1}–{:.1}°, locus deviation mean {:+.2} %, max |{:.2}| %",
        s.delta_mm,
        s.delta_r2.unwrap(),
        s.psi_deg_range[0],
        s.psi_deg_range[1],
        100.0 * l.deviation_mean_rel.unwrap(),
        100.0 * l.deviation_max_abs_rel.unwrap()
    );
    assert!(s.psi_deg_range[0] > 15.0 && s.psi_deg_range[1] < 50.0);
    assert!(l.deviation_max_abs_rel.unwrap() < 0.10);
}

#[test]
fn specimen_column_gives_one_reduction_per_specimen_and_a_pooled_result() {
    let (g, d1, d2) = (0.5, 8.0, 14.0);
    let one = |id: &str, delta: f64| {
        cbt_csv(g, delta)
            .lines()
            .skip(1)
            .map(|l| format!("{id},{l}\n"))
            .collect::<String>()
    };
    let text = format!(
        "specimen,displacement_mm,load_N,crack_length_mm\n{}{}",
        one("S1", d1),
        one("S2", d2)
    );
    let dir = scratch("spec");
    let p = dir.join("two.csv");
    std::fs::write(&p, text).unwrap();
    let run = reduce_files(&[p], &paper_config(), &CleaningOptions::default()).unwrap();
    let names: Vec<&str> = run.summary.specimens.iter().map(|s| s.specimen.as_str()).collect();
    assert_eq!(names, ["two:S1", "two:S2"]);
    assert!((run.summary.specimens[0].delta_mm / d1 - 1.0).abs() < 1e-9);
    assert!((run.summary.specimens[1].delta_mm / d2 - 1.0).abs() < 1e-9);
    let pooled = run.summary.pooled.mode_i.as_ref().unwrap();
    assert_eq!((pooled.specimens, pooled.points), (2, 78));
    assert!((pooled.g_ic_n_per_mm.unwrap() / g - 1.0).abs() < 1e-9);
    assert!(pooled.delta_r2.unwrap() < 1.0);
}

#[path = "reduce/cli.rs"]
mod cli;
