//! Specimen calibration (`czm-fit calibrate`, `--calibrate` on the fit): a modulus and a
//! crack length recovered from the model's own curves, the measured records of
//! `../shared/data/real/hartlen_dcb` matched in their initial slope, and the command's files.
use std::path::{Path, PathBuf};
use std::process::Command;

use czm_fit::analysis::{initial_line, CalibrationTarget, CALIBRATION_TOLERANCE, CALIBRATION_WINDOW};
use czm_fit::doe::{ForwardModel, ModeIForward, ParamVector};
use czm_fit::io::read_dcb_config;
use czm_fit::material::{Material, Orthotropic};
use czm_fit::reduction::CleaningOptions;
use czm_fit::specimen::DcbConfig;
use czm_fit::workflow::{self, CalibrateJob, ForwardKind, ReduceJob};

mod common;
use common::{repo, scratch};

/// The paper's §5.1 specimen.
fn paper() -> DcbConfig {
    read_dcb_config(&repo("configs/paper_mode1_a50.toml")).unwrap()
}

/// Writes `cfg`'s beam-model curve as a record `displacement_mm,load_N`, with τ_cr = 30 MPa:
/// a law whose process zone starts above 30 % of the peak load, so that the record is
/// exactly linear over the calibration window.
fn beam_record(cfg: &DcbConfig, path: &Path) {
    let model = ModeIForward::beam(cfg).unwrap();
    let curve = model
        .simulate(&ParamVector::tau_k0(30.0, cfg.cohesive.k0_n_per_mm3))
        .unwrap();
    let onset = curve
        .points
        .iter()
        .find(|p| p.process_zone_mm > cfg.specimen.crack_length_mm)
        .unwrap();
    assert!(onset.load_n > CALIBRATION_WINDOW[1] * curve.peak().unwrap().load_n);
    let mut text = String::from("displacement_mm,load_N\n");
    for p in &curve.points {
        text.push_str(&format!("{:e},{:e}\n", p.opening_mm, p.load_n));
    }
    std::fs::write(path, text).unwrap();
}

fn write_config(cfg: &DcbConfig, path: &Path) -> PathBuf {
    std::fs::write(path, toml::to_string(cfg).unwrap()).unwrap();
    path.to_path_buf()
}

fn job(exp: PathBuf, config: PathBuf, target: CalibrationTarget) -> CalibrateJob {
    CalibrateJob {
        exp,
        format: Default::default(),
        cleaning: CleaningOptions::default(),
        window: None,
        config,
        target,
        model: ForwardKind::Beam,
        k0: None,
        skip_plausibility: false,
    }
}

#[test]
fn the_modulus_and_the_crack_length_of_a_models_own_curve_are_recovered() {
    // The record is the beam model's curve with E = 50 GPa (a₀ = 55 mm); calibrated from the
    // config's 70 GPa (a₀ = 50 mm). The curve is exactly linear until the cohesive onset,
    // above the window (`beam_record`), so the initial line is the model's compliance and the calibration returns the value to its own tolerance: a
    // relative compliance error ε gives a relative modulus error ≈ ε and a relative a₀ error
    // ≈ ε/3 (C ∝ a³); a₀ also moves the beam's nodes, so it gets 10ε.
    // An orthotropic arm's modulus is its E₁ (E₂ and G₁₂ scaled with it), and the calibration
    // names that field.
    let dir = scratch("recovered");
    for (target, truth, orthotropic, field) in [
        (CalibrationTarget::Modulus, 50000.0, false, "adherend.e"),
        (CalibrationTarget::CrackLength, 55.0, false, "specimen.crack_length_mm"),
        (CalibrationTarget::Modulus, 50000.0, true, "adherend.e1"),
    ] {
        let mut nominal = paper();
        if orthotropic {
            nominal.adherend = Material::Orthotropic(Orthotropic {
                e1: nominal.adherend.axial_modulus(),
                e2: 10000.0,
                g12: 5000.0,
                nu12: 0.3,
                nu23: Some(0.3),
            });
        }
        let mut record_cfg = nominal.clone();
        match target {
            CalibrationTarget::Modulus => record_cfg.adherend = record_cfg.adherend.with_axial_modulus(truth),
            CalibrationTarget::CrackLength => record_cfg.specimen.crack_length_mm = truth,
        }
        let exp = dir.join(format!("{}.csv", target.name()));
        beam_record(&record_cfg, &exp);
        let config = write_config(&nominal, &dir.join("nominal.toml"));
        let run = workflow::calibrate(&job(exp, config, target)).unwrap();
        let c = &run.calibration;
        assert_eq!(c.field, field);
        println!(
            "{}: {} → {} in {} elastic runs (initial line R² {})",
            target.name(),
            c.nominal,
            c.calibrated,
            c.steps.len(),
            run.line.r2
        );
        let bound = match target {
            CalibrationTarget::Modulus => 2.0 * CALIBRATION_TOLERANCE,
            CalibrationTarget::CrackLength => 10.0 * CALIBRATION_TOLERANCE,
        };
        assert!((c.calibrated / truth - 1.0).abs() < bound, "{c:?}");
        assert!(
            c.relative_mismatch <= CALIBRATION_TOLERANCE && c.steps.len() <= 6,
            "{c:?}"
        );
        assert!(run.cbt.is_err(), "a record without crack lengths has no C^(1/3) check");
    }
}

#[test]
fn calibrate_writes_its_files_and_refuses_an_unknown_target() {
    let dir = scratch("command");
    let mut record_cfg = paper();
    record_cfg.adherend = record_cfg.adherend.with_axial_modulus(60000.0);
    let exp = dir.join("record.csv");
    beam_record(&record_cfg, &exp);
    let config = write_config(&paper(), &dir.join("paper.toml"));
    let out = dir.join("out");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "calibrate".to_string(),
            "--exp".into(),
            exp.display().to_string(),
            "--config".into(),
            config.display().to_string(),
            "--model".into(),
            "beam".into(),
            "--out".into(),
            out.display().to_string(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        Command::new(env!("CARGO_BIN_EXE_czm-fit"))
            // never the user's run cache, and a cold one per test process
            .env(
                "CZM_FIT_CACHE",
                std::env::temp_dir().join(format!("czm-fit-test-runs-{}", std::process::id())),
            )
            .args(&args)
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap()
    };
    let bad = run(&["--calibrate", "bogus"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("modulus or crack-length"));
    assert!(!out.exists(), "a refused command writes nothing");
    let ok = run(&[]);
    let stdout = String::from_utf8_lossy(&ok.stdout);
    assert!(ok.status.success(), "{stdout}{}", String::from_utf8_lossy(&ok.stderr));
    assert!(
        stdout.contains("adherend.e = ") && stdout.contains("after 4 elastic runs"),
        "{stdout}"
    );
    let calibrated = read_dcb_config(&out.join("calibrated.toml")).unwrap();
    assert!((calibrated.adherend.axial_modulus() / 60000.0 - 1.0).abs() < 2.0 * CALIBRATION_TOLERANCE);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap()).unwrap();
    assert_eq!(json["calibration"]["target"], "modulus");
    assert!(json["initial_line"]["r2"].as_f64().unwrap() > 0.999);
    let png = std::fs::read(out.join("calibration.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
}

/// The measured records' folder, or `None` (with a note) when it is absent.
fn hartlen_dir() -> Option<PathBuf> {
    let dir = repo("../shared/data/real/hartlen_dcb");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "skipped: {} is absent (the measured records are not part of a clone)",
            dir.display()
        );
        None
    }
}

#[test]
fn each_measured_record_reduces_to_the_authors_plateau_and_calibrates_to_its_initial_slope() {
    // Issue 12: a calibrated modulus that makes the initial slope match within 1 %. The
    // slope of the simulated curve is measured as the record's is (the same load window),
    // so this checks the elastic compliance of the calibration against the full forward run.
    let Some(data) = hartlen_dir() else { return };
    let dir = scratch("hartlen");
    let base = read_dcb_config(&repo("configs/hartlen_dcb06_isotropic.toml")).unwrap();
    // row 1 of CrackExt of each record and the author's median G_I for a − a₀ > 5 mm (its
    // README): issue 12 asks for the plateau within 3 % of it, from the raw export
    for (specimen, a0, author_g) in [
        ("DCB-01", 37.64, 0.997),
        ("DCB-06", 41.53, 0.996),
        ("DCB-09", 41.25, 0.924),
    ] {
        let mut cfg = base.clone();
        cfg.specimen.crack_length_mm = a0;
        let config = write_config(&cfg, &dir.join(format!("{specimen}.toml")));
        let job = CalibrateJob {
            format: "opening=Disp,load=Force,crack=CrackExt"
                .parse::<czm_fit::io::ColumnMap>()
                .map_or_else(
                    |e| panic!("{e}"),
                    |columns| czm_fit::io::RecordFormat {
                        delimiter: None,
                        columns: Some(columns),
                    },
                ),
            model: ForwardKind::Ssph,
            ..job(
                data.join(format!("{specimen}_Toughness.csv")),
                config,
                CalibrationTarget::Modulus,
            )
        };
        let reduced = workflow::reduce(&ReduceJob {
            files: vec![job.exp.clone()],
            config: Some(repo("configs/hartlen_dcb_specimen.toml")),
            format: job.format.clone(),
            ..ReduceJob::default()
        })
        .unwrap_or_else(|e| panic!("{specimen}: {e}"));
        let g = reduced.summary.specimens[0].g_plateau_n_per_mm;
        println!(
            "{specimen}: plateau G {g:.4} N/mm, the author's median {author_g} ({:+.2} %)",
            100.0 * (g / author_g - 1.0)
        );
        assert!((g / author_g - 1.0).abs() < 0.03, "{specimen}: {g}");
        let run = workflow::calibrate(&job).unwrap_or_else(|e| panic!("{specimen}: {e}"));
        let c = &run.calibration;
        let model = ModeIForward::ssph(&run.config, czm_fit::par::Par::default()).unwrap();
        let curve = model
            .simulate(&ParamVector::tau_k0(cfg.cohesive.tau_mpa, cfg.cohesive.k0_n_per_mm3))
            .unwrap();
        let points: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.opening_mm, p.load_n)).collect();
        let simulated = initial_line(&points, CALIBRATION_WINDOW).unwrap();
        let slope_error = simulated.compliance_mm_per_n / run.line.compliance_mm_per_n - 1.0;
        let cbt = run.cbt.as_ref().map(|k| k.implied_modulus_mpa).unwrap_or(f64::NAN);
        println!(
            "{specimen}: E {} → {:.0} MPa (C^(1/3) slope: {cbt:.0} MPa); record C {:.5e} mm/N (R² {:.4}), \
             simulated {:.5e} mm/N ({:+.3} %)",
            c.nominal,
            c.calibrated,
            run.line.compliance_mm_per_n,
            run.line.r2,
            simulated.compliance_mm_per_n,
            100.0 * slope_error
        );
        assert!(slope_error.abs() < 0.01, "{specimen}: {slope_error}");
        for w in &run.warnings {
            println!("  warning: {w}");
        }
    }
    // DCB-01 (a₀ 37.64 mm) against the config of DCB-06 (a₀ 41.53 mm): another specimen
    let job = CalibrateJob {
        format: czm_fit::io::RecordFormat {
            delimiter: None,
            columns: Some("opening=Disp,load=Force,crack=CrackExt".parse().unwrap()),
        },
        model: ForwardKind::Beam,
        ..job(
            data.join("DCB-01_Toughness.csv"),
            repo("configs/hartlen_dcb06_isotropic.toml"),
            CalibrationTarget::Modulus,
        )
    };
    let run = workflow::calibrate(&job).unwrap();
    assert!(
        run.warnings
            .iter()
            .any(|w| w.contains("first crack length is 37.64 mm")),
        "{:?}",
        run.warnings
    );
}
