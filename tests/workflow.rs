//! The jobs behind the subcommands (`czm_fit::workflow`), called as the CLI calls them:
//! argument errors first, then a forward run against the solver it wraps, a fit with its
//! design as asked, and a run that stops early (through the binary: what it writes).
use std::path::{Path, PathBuf};

use czm_fit::cohesive::BilinearLaw;
use czm_fit::par::Par;
use czm_fit::solver::run;
use czm_fit::specimen::DcbConfig;
use czm_fit::workflow::{self, FitJob, ForwardKind, ParamRange, Silent, SimulateJob};

mod common;
use common::{repo, scratch};

/// The paper specimen of §5.1 on a coarse (fast) discretization, written to `dir`.
fn coarse_paper_config(dir: &Path) -> (DcbConfig, PathBuf) {
    let mut cfg = czm_fit::io::read_dcb_config(&repo("configs/paper_mode1_a50.toml")).unwrap();
    cfg.discretization.adherend = [4.0, 2.0];
    cfg.discretization.crack_path_dx = Some(2.0);
    cfg.discretization.cohesive = 0.5;
    cfg.loading.steps = 100;
    let path = dir.join("coarse.toml");
    std::fs::write(&path, toml::to_string(&cfg).unwrap()).unwrap();
    (cfg, path)
}

fn fit_job(exp: PathBuf) -> FitJob {
    FitJob::new(exp, ForwardKind::Ssph)
}

#[test]
fn a_range_given_as_one_value_or_three_is_refused() {
    for bad in ["10", "8,16,20", ""] {
        let e = bad.parse::<ParamRange>().unwrap_err().to_string();
        assert!(e.contains("two numbers low,high"), "{bad}: {e}");
    }
    assert_eq!("8,16".parse::<ParamRange>().unwrap().bounds(), [8.0, 16.0]);
}

#[test]
fn bad_lambda_and_bad_ranges_are_refused_by_the_library_before_any_run() {
    let exp = repo("experiments/mode1.csv");
    let e = workflow::fit(
        &FitJob {
            lambda: -0.1,
            ..fit_job(exp.clone())
        },
        &Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("0 ≤ λ ≤ 1") && e.contains("-0.1"), "{e}");
    let e = workflow::sweep(&fit_job(exp.clone()), &[0.0, 1.5], &Silent)
        .unwrap_err()
        .to_string();
    assert!(e.contains("0 ≤ λ ≤ 1") && e.contains("1.5"), "{e}");
    let e = workflow::fit(
        &FitJob {
            tau_range: Some(ParamRange::new(16.0, 8.0)),
            model: ForwardKind::Beam,
            ..fit_job(exp)
        },
        &Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("tau range") && e.contains("0 < low < high"), "{e}");
}

#[test]
fn simulate_on_a_coarse_paper_config_returns_the_peak_of_the_solver() {
    let dir = scratch("simulate");
    let (cfg, path) = coarse_paper_config(&dir.0);
    let sim = workflow::simulate(&SimulateJob {
        config: path,
        ..SimulateJob::default()
    })
    .unwrap();
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let curve = run(&cfg.build(Par::default()).unwrap(), &law, &cfg.loading).unwrap();
    let peak = curve.peak().unwrap();
    println!(
        "coarse paper specimen: peak {:.3} N at {:.4} mm",
        peak.load_n, peak.opening_mm
    );
    assert_eq!(sim.peak.load_n, peak.load_n);
    assert_eq!(sim.summary.peak_load_n, peak.load_n);
    assert_eq!(sim.curve.points.len(), curve.points.len());
    assert!(sim.against_reference.is_none() && sim.reference.is_none());
    let overridden = workflow::simulate(&SimulateJob {
        config: dir.0.join("coarse.toml"),
        gic: Some(-1.0),
        ..SimulateJob::default()
    })
    .unwrap_err()
    .to_string();
    assert!(overridden.contains("after the command-line overrides"), "{overridden}");
}

/// `simulate --model beam` runs the fits' beam model of the same config (its curve, no SSPH
/// setup statistics), and refuses a specimen that is not pure mode I by name, as the fit does.
#[test]
fn simulate_on_the_beam_model_is_the_beam_models_curve_and_refuses_mixed_mode() {
    let dir = scratch("simulate-beam");
    let (cfg, path) = coarse_paper_config(&dir.0);
    let sim = workflow::simulate(&SimulateJob {
        config: path.clone(),
        model: ForwardKind::Beam,
        ..SimulateJob::default()
    })
    .unwrap();
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let curve = cfg.build_beam().unwrap().run(&law, &cfg.loading).unwrap();
    assert_eq!(sim.curve.points.len(), curve.points.len());
    assert_eq!(sim.summary.peak_load_n, curve.peak().unwrap().load_n);
    assert!(sim.summary.model == "beam" && sim.summary.setup.is_none());
    let mut mixed = cfg.clone();
    mixed.specimen.ratio_r = -2.0;
    let mixed_path = dir.0.join("mixed.toml");
    std::fs::write(&mixed_path, toml::to_string(&mixed).unwrap()).unwrap();
    let e = workflow::simulate(&SimulateJob {
        config: mixed_path,
        model: ForwardKind::Beam,
        ..SimulateJob::default()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("--model beam") && e.contains("pure mode I"), "{e}");
    // the fit's beam model refuses it the same way, before any run (it fitted a mixed-mode
    // record with one symmetric arm and reported τ_cr four times the truth)
    let e = workflow::fit(
        &FitJob {
            config: Some(dir.0.join("mixed.toml")),
            // past the record's check (a mode I record), to the model
            skip_plausibility: true,
            ..FitJob::new(repo("experiments/mode1.csv"), ForwardKind::Beam)
        },
        &Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("--model beam") && e.contains("pure mode I"), "{e}");
}

#[test]
fn a_fit_with_three_centre_points_records_them_and_names_its_record() {
    let dir = scratch("centre");
    let (_, config) = coarse_paper_config(&dir.0);
    let job = FitJob {
        config: Some(config),
        centre: 3,
        ..fit_job(repo("experiments/mode1.csv"))
    };
    let run = workflow::fit(&job, &Silent).unwrap();
    let first: Vec<_> = run.result.design.iter().filter(|d| d.stage == 0).collect();
    let centre = first.iter().filter(|d| d.coded == [0.0, 0.0]).count();
    assert_eq!((first.len(), centre), (11, 3), "4 factorial, 4 axial, 3 centre points");
    assert_eq!(run.inputs["options"]["centre"], 3);
    assert_eq!(run.inputs["options"]["region"]["factors"][1]["name"], "k0_i");
    assert_eq!(
        run.inputs["options"]["region"]["factors"][1]["scale"], "log",
        "K₀ coded in log space by default"
    );
    assert_eq!(
        run.exp_label, "mode1.csv",
        "a record without a comment is named by its file"
    );
    assert_eq!(run.fitted.peak().map(|p| p.load_n > 0.0), Some(true));
}

/// τ_cr = 60 MPa with K₀ = 1e4 on the paper specimen: the load drops suddenly and Newton
/// stops at step 102 under displacement control (a stress case of `bench stress`; step 74 on
/// the previous 2:1 particles: where Newton gives up depends on the discretization).
#[test]
fn simulate_that_stops_early_writes_only_the_partial_curve_and_names_it() {
    let dir = scratch("partial");
    let out = dir.0.join("out");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        // never the user's run cache, and a cold one per test process
        .env(
            "CZM_FIT_CACHE",
            std::env::temp_dir().join(format!("czm-fit-test-runs-{}", std::process::id())),
        )
        .args([
            "simulate",
            "--config",
            "configs/paper_mode1_a50.toml",
            "--tau",
            "60",
            "--k0",
            "10000",
            "--out",
        ])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(err.contains("step 102") && err.contains("partial_curve.csv"), "{err}");
    let files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != czm_fit::report::MANIFEST)
        .collect();
    assert_eq!(files, ["partial_curve.csv"]);
    let text = std::fs::read_to_string(out.join("partial_curve.csv")).unwrap();
    let curve_csv = czm_fit::report::curve_csv(&czm_fit::solver::Curve::default(), None);
    assert_eq!(
        text.lines().next(),
        curve_csv.lines().next(),
        "the columns of curve.csv"
    );
    assert_eq!(
        text.lines().count(),
        1 + 1 + 101,
        "header, unloaded state, 101 converged steps"
    );
}

/// Every run of the design fails (an energy-balance tolerance of 1e-6 no curve meets): the
/// fit exits non-zero with how many failed and why, and still writes `failed/design.csv` (each
/// run with its reason) and `failed/fit.json` (inputs, record_cleaning, failure), beside what
/// an earlier fit into the same folder wrote, which stays.
#[test]
fn a_fit_whose_design_runs_fail_writes_the_runs_and_their_reasons() {
    let dir = scratch("failed-design");
    let (mut cfg, config) = coarse_paper_config(&dir.0);
    cfg.loading.max_energy_error = 1e-6;
    std::fs::write(&config, toml::to_string(&cfg).unwrap()).unwrap();
    let out = dir.0.join("out");
    // the outputs of an earlier fit into the folder, as its manifest names them
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("curves.csv"), "earlier").unwrap();
    std::fs::write(
        out.join(".czm-fit-outputs.json"),
        r#"{"outputs": {"fit": ["curves.csv"]}}"#,
    )
    .unwrap();
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        // never the user's run cache, and a cold one per test process
        .env(
            "CZM_FIT_CACHE",
            std::env::temp_dir().join(format!("czm-fit-test-runs-{}", std::process::id())),
        )
        .args(["--quiet", "--exp", "experiments/mode1.csv", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(
        err.contains("9 of 9 runs of design 0 failed; most common (9 runs): the energy balance")
            && err.contains("design.csv"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("failed/design.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 9, "{csv}");
    assert!(
        rows.iter()
            .all(|r| r.ends_with("(docs/stress.md)") || r.contains("energy balance")),
        "{csv}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("failed/fit.json")).unwrap()).unwrap();
    assert!(
        json["record_cleaning"].is_object() && json["inputs"]["experiment"].is_string(),
        "{json}"
    );
    assert_eq!(std::fs::read_to_string(out.join("curves.csv")).unwrap(), "earlier");
    let failure = &json["failure"];
    assert_eq!(failure["design"].as_array().map(Vec::len), Some(9));
    assert!(
        failure["error"].as_str().is_some_and(|e| e.contains("9 of 9 runs")),
        "{failure}"
    );
}

/// `bench stress --only` with a name that is no case is refused before any run, with the
/// names of the cases.
#[test]
fn bench_stress_refuses_an_unknown_case_and_lists_the_known_ones() {
    let e = workflow::bench_stress(&repo("configs/paper_mode1_a50.toml"), true, &["bogus".into()], &Silent)
        .unwrap_err()
        .to_string();
    let cfg = czm_fit::io::read_dcb_config(&repo("configs/paper_mode1_a50.toml")).unwrap();
    let first = czm_fit::bench::stress::stress_cases(&cfg)[0].name;
    assert!(
        e.contains("--only") && e.contains("'bogus'") && e.contains(first),
        "{e}"
    );
}

/// `sweep --distributions` records what the cleaning of the record did, as every command
/// does: `table4.json` holds the `record_cleaning` receipt beside the fits (distribution 1,
/// the coarsest: a few seconds). The distributions are the SSPH model's; the beam model,
/// which has none, is refused.
#[test]
fn distribution_fits_write_the_record_cleaning_receipt() {
    let dir = scratch("table4");
    let beam = FitJob {
        model: ForwardKind::Beam,
        ..fit_job(repo("experiments/mode1.csv"))
    };
    let e = workflow::fit_distributions(&beam, &[1], &Silent)
        .unwrap_err()
        .to_string();
    assert!(e.contains("the beam model has none"), "{e}");
    let job = FitJob {
        model: ForwardKind::Ssph,
        ..fit_job(repo("experiments/mode1.csv"))
    };
    let run = workflow::fit_distributions(&job, &[1], &Silent).unwrap();
    assert_eq!(run.fits.len(), 1);
    czm_fit::report::write_table4(&dir.0, &run).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.0.join("table4.json")).unwrap()).unwrap();
    assert_eq!(
        json["record_cleaning"],
        serde_json::to_value(&run.record_cleaning).unwrap()
    );
    assert!(json["record_cleaning"].is_object(), "{json}");
    assert_eq!(json["fits"][0]["number"], 1);
}

/// A fit of the trilinear law with a power-law bridging part (`bridge_exponent`) through
/// `simulate --params`: the exponent reaches the law and the summary; n = 1 is the linear
/// bridging part (the same curve on the SSPH model, round-off apart), n = 2.5 moves the
/// propagation's load; an exponent outside 0.5–5 is refused naming its range, before any run.
#[test]
fn simulate_takes_the_bridging_exponent_of_a_fit() {
    let dir = scratch("simulate-power-bridge");
    let (_, config) = coarse_paper_config(&dir.0);
    let run = |exponent: Option<&str>| {
        let fit = dir.0.join(format!("fit-{}.json", exponent.unwrap_or("linear")));
        let extra = exponent.map_or(String::new(), |n| format!(r#", "bridge_exponent": {n}"#));
        std::fs::write(
            &fit,
            format!(
                r#"{{"result": {{"refined": {{"law": "trilinear", "parameters":
                {{"k0": 2940.0, "tau_tip": 11.6, "g_tip": 0.4663, "tau_bridge": 2.0, "g_bridge": 0.5{extra}}}}}}}}}"#
            ),
        )
        .unwrap();
        workflow::simulate(&SimulateJob {
            config: config.clone(),
            params: vec![fit],
            ..SimulateJob::default()
        })
    };
    let linear = run(None).unwrap();
    let one = run(Some("1.0")).unwrap();
    let tail = run(Some("2.5")).unwrap();
    assert_eq!(one.summary.law_parameters["bridge_exponent"], 1.0);
    assert_eq!(tail.summary.law_parameters["bridge_exponent"], 2.5);
    assert!(!linear.summary.law_parameters.contains_key("bridge_exponent"));
    // the same steps and loads to round-off amplified by the Newton tolerance
    assert_eq!(linear.curve.points.len(), one.curve.points.len());
    let peak = linear.curve.peak().unwrap().load_n;
    for (a, b) in linear.curve.points.iter().zip(&one.curve.points) {
        assert!((a.load_n - b.load_n).abs() < 1e-6 * peak, "{a:?} against {b:?}");
    }
    // n = 2.5 releases G₂ at smaller openings: other loads once the bridging zone forms
    let moved = (linear.curve.points.iter())
        .filter_map(|p| Some((tail.curve.load_at(p.opening_mm)? - p.load_n).abs()))
        .fold(0.0, f64::max);
    println!("n = 2.5 against the linear bridging part: loads differ by up to {moved:.2} N (peak {peak:.1} N)");
    assert!(moved > 1e-2 * peak, "{moved} N");
    let e = run(Some("7.0")).unwrap_err().to_string();
    assert!(e.contains("bridge_exponent") && e.contains("0.5 ≤ n ≤ 5"), "{e}");
}

/// `simulate --params fit.json --reference REC` with a trilinear fit: the law of the fit
/// replaces the config's, and `summary.json` carries `reference: {peak_rel_error, e_f}`.
/// The reference is the same run's own curve, so both are zero to the interpolation of
/// E_f; a wrong law (the config's bilinear one) is far from it.
/// A mixed-mode curve is reduced with its own arm loads and displacements, as its record is:
/// the run's own curve written as a two-load record gives the figures of the simulated one
/// (it was reduced as mode I, F₂ = F₁, which put the R = −2 curve's Δ at 90 mm against the
/// record's 22 mm).
#[test]
fn the_r_curve_of_a_mixed_mode_curve_is_reduced_with_its_two_arm_loads() {
    let dir = scratch("simulate-mixed-r-curve");
    let config = repo("configs/mixed_R-2_a80.toml");
    let first = workflow::simulate(&SimulateJob {
        config: config.clone(),
        ..SimulateJob::default()
    })
    .unwrap();
    let mut csv = String::from("delta1_mm,delta2_mm,load1_N,load2_N,crack_length_mm\n");
    for p in first.curve.points.iter().skip(1) {
        csv.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e}\n",
            p.delta1_mm, p.delta2_mm, p.load_n, p.load2_n, p.crack_length_mm
        ));
    }
    let reference = dir.0.join("own.csv");
    std::fs::write(&reference, csv).unwrap();
    let second = workflow::simulate(&SimulateJob {
        config,
        reference: Some(reference),
        ..SimulateJob::default()
    })
    .unwrap();
    let c = second.summary.reference.unwrap().r_curve.unwrap();
    println!("own mixed curve as reference: {c:?}");
    let rel = |x: f64, y: f64| (x / y - 1.0).abs();
    assert!(rel(c.simulated.delta_mm, c.record.delta_mm) < 1e-9, "{c:?}");
    assert!(
        rel(c.simulated.plateau_g_n_per_mm, c.record.plateau_g_n_per_mm) < 1e-9,
        "{c:?}"
    );
    assert!(
        rel(c.simulated.initiation_g_n_per_mm, c.record.initiation_g_n_per_mm) < 1e-9,
        "{c:?}"
    );
    // the record's R-curve is drawn over the simulated one, and the mode II law beside the mode I
    let overlay = second.reference_r_curve.unwrap();
    assert!(overlay.len() > 3, "{overlay:?}");
    assert!(
        second.shear_law_curve.is_some(),
        "a mixed-mode curve draws the mode II law"
    );
}

#[test]
fn simulate_with_a_trilinear_fit_writes_the_reference_comparison() {
    let dir = scratch("simulate-trilinear");
    let (_, config) = coarse_paper_config(&dir.0);
    let fit = dir.0.join("fit.json");
    std::fs::write(
        &fit,
        r#"{"result": {"refined": {"law": "trilinear", "parameters":
            {"k0": 2940.0, "tau_tip": 11.6, "g_tip": 0.4663, "tau_bridge": 2.0, "g_bridge": 0.5}}}}"#,
    )
    .unwrap();
    let first = workflow::simulate(&SimulateJob {
        config: config.clone(),
        params: vec![fit.clone()],
        ..SimulateJob::default()
    })
    .unwrap();
    assert_eq!(first.summary.law, "trilinear");
    assert_eq!(first.summary.law_parameters["tau_bridge"], 2.0);
    assert!(first.summary.cohesive.is_none() && first.summary.reference.is_none());
    let reference = dir.0.join("reference.csv");
    // the run's own curve with its crack lengths, in round-trip precision; and the same
    // record with every load 10 % higher
    let record = |scale: f64| {
        let mut csv = String::from("displacement_mm,load_N,crack_length_mm\n");
        for p in first.curve.points.iter().skip(1) {
            csv.push_str(&format!(
                "{:e},{:e},{:e}\n",
                p.opening_mm,
                scale * p.load_n,
                p.crack_length_mm
            ));
        }
        csv
    };
    std::fs::write(&reference, record(1.0)).unwrap();
    let out = dir.0.join("out");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        .arg("simulate")
        .arg("--config")
        .arg(&config)
        .arg("--params")
        .arg(&fit)
        .arg("--reference")
        .arg(&reference)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.contains("trilinear law from"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let (peak, e_f) = (
        summary["reference"]["peak_rel_error"].as_f64().unwrap(),
        summary["reference"]["e_f"].as_f64().unwrap(),
    );
    println!("own curve as reference: peak {peak:e}, E_f {e_f:e}");
    assert!(peak.abs() < 1e-9 && e_f < 1e-3, "{summary}");
    assert_eq!(summary["law"], "trilinear");
    // the R-curves: the record's (its crack column) and the simulated one are the same points
    // reduced by the same rule, so their figures are equal; the overlay is drawn
    let r_curve = &summary["reference"]["r_curve"];
    println!("R-curves of the own curve: {r_curve}");
    assert_eq!(r_curve["record"], r_curve["simulated"], "{summary}");
    let plateau = r_curve["simulated"]["plateau_g_n_per_mm"].as_f64().unwrap();
    assert!(plateau > 0.4663, "a bridging law's plateau above G₁: {r_curve}");
    assert!(out.join("r_curve.png").is_file());
    // loads 10 % higher: G = 3Fδ/(2B(a + Δ)) 10 % higher at every record, Δ (the ratio of the
    // C^(1/3) line's intercept and slope) and the plateau's records unchanged
    let scaled = dir.0.join("scaled.csv");
    std::fs::write(&scaled, record(1.1)).unwrap();
    let against_scaled = workflow::simulate(&SimulateJob {
        config: config.clone(),
        params: vec![fit.clone()],
        reference: Some(scaled),
        ..SimulateJob::default()
    })
    .unwrap();
    let c = against_scaled.summary.reference.unwrap().r_curve.unwrap();
    let rel = |x: f64, y: f64| (x / y - 1.0).abs();
    assert!(rel(c.record.delta_mm, c.simulated.delta_mm) < 1e-9, "{c:?}");
    assert!(
        rel(c.record.initiation_g_n_per_mm, 1.1 * c.simulated.initiation_g_n_per_mm) < 1e-9,
        "{c:?}"
    );
    assert!(
        rel(c.record.plateau_g_n_per_mm, 1.1 * c.simulated.plateau_g_n_per_mm) < 1e-9,
        "{c:?}"
    );
    assert_eq!(
        c.record.plateau_start_extension_mm,
        c.simulated.plateau_start_extension_mm
    );
    let overlay = against_scaled.reference_r_curve.unwrap();
    assert!(overlay.len() > 3 && overlay.iter().all(|&(da, g)| da > 0.0 && g > 0.0));
    // a reference that opens a quarter further than the config's run: the run extends to its
    // end and E_f compares over all of it (before, over the config's range only)
    let config_end = first.curve.points.last().unwrap().opening_mm;
    let longer = dir.0.join("longer.csv");
    let mut csv = String::from("displacement_mm,load_N\n");
    for p in first.curve.points.iter().skip(1) {
        csv.push_str(&format!("{:e},{:e}\n", 1.25 * p.opening_mm, p.load_n));
    }
    std::fs::write(&longer, csv).unwrap();
    let against_longer = workflow::simulate(&SimulateJob {
        config: config.clone(),
        params: vec![fit.clone()],
        reference: Some(longer),
        skip_plausibility: true,
        ..SimulateJob::default()
    })
    .unwrap();
    let compared = against_longer.summary.reference.unwrap().compared_mm;
    assert!(
        (compared[1] / (1.25 * config_end) - 1.0).abs() < 1e-9,
        "{compared:?} against the reference's end {}",
        1.25 * config_end
    );
    assert!(against_longer.curve.points.last().unwrap().opening_mm >= 1.25 * config_end);
    // the bilinear law of the config against the same reference
    let bilinear = workflow::simulate(&SimulateJob {
        config,
        reference: Some(reference),
        ..SimulateJob::default()
    })
    .unwrap();
    let r = bilinear.summary.reference.unwrap();
    assert!(r.e_f > 0.05 && r.peak_difference < -0.05, "{r:?}");
}

/// `simulate --band` on the beam model of the coarse paper specimen. The law's part of the
/// peak's standard deviation is s θ ∂P_peak/∂θ for a variance s² of ln τ_cr alone, against
/// central differences of the peak of two runs at τ_cr e^(±h): their O(h²) truncation,
/// measured 0.8 % at h = 1 % and 7e-6 at h = 0.2 % (the h² scaling gives 3e-4), is what the
/// tolerance 1e-3 at h = 0.2 % allows for. The modulus part is half the difference of the peaks
/// at E (1 ± σ_E), and the two add in quadrature. Without a source, with σ_E out of range or
/// without --band, or with a fit of another law's parameter, the band is refused by name.
#[test]
fn the_band_propagates_the_fits_covariance_and_the_modulus() {
    let dir = scratch("band");
    let (cfg, path) = coarse_paper_config(&dir.0);
    let (s, h, sd_e): (f64, f64, f64) = (0.05, 0.002, 0.05);
    let (tau, g_ic) = (cfg.cohesive.tau_mpa, cfg.cohesive.g_ic_n_per_mm);
    let fit_of = |name: &str, file: &str| {
        let fit = dir.0.join(file);
        let text = format!(
            r#"{{"inputs": {{"g_ic_n_per_mm": {g_ic}}}, "result": {{"refined": {{"parameters": {{"tau_i": {tau}}}}},
                "uncertainty_basis": {{"parameters": ["{name}"], "covariance_log": [[{}]]}}}}}}"#,
            s * s
        );
        std::fs::write(&fit, text).unwrap();
        fit
    };
    let fit = fit_of("tau_i", "fit.json");
    let job = SimulateJob {
        config: path.clone(),
        model: ForwardKind::Beam,
        ..SimulateJob::default()
    };
    let peak = |job: SimulateJob| workflow::simulate(&job).unwrap().summary.peak_load_n;
    let band_of = |job: SimulateJob| workflow::simulate(&job).unwrap().summary.band.unwrap();
    let law = band_of(SimulateJob {
        params: vec![fit.clone()],
        band: true,
        ..job.clone()
    });
    assert_eq!(law.parameters, ["tau_i"]);
    let sd_law = (law.peak_95_n[1] - law.peak_n) / czm_fit::analysis::Z_95;
    let at_tau = |f: f64| {
        peak(SimulateJob {
            tau: Some(tau * f),
            ..job.clone()
        })
    };
    let expected = s * (at_tau(h.exp()) - at_tau((-h).exp())) / (2.0 * h);
    println!("peak sd of the law part {sd_law:.5} N against the differences' {expected:.5} N");
    assert!((sd_law / expected - 1.0).abs() < 1e-3, "{sd_law} against {expected}");
    // the modulus part alone, against the runs on configs with every modulus scaled
    let at_modulus = |f: f64| {
        let mut c = cfg.clone();
        c.adherend = c.adherend.with_axial_modulus(f * c.adherend.axial_modulus());
        let p = dir.0.join(format!("modulus-{f}.toml"));
        std::fs::write(&p, toml::to_string(&c).unwrap()).unwrap();
        peak(SimulateJob {
            config: p,
            ..job.clone()
        })
    };
    let sd_modulus = 0.5 * (at_modulus(1.0 + sd_e) - at_modulus(1.0 - sd_e));
    let modulus = band_of(SimulateJob {
        band: true,
        modulus_sd: Some(sd_e),
        ..job.clone()
    });
    assert!(modulus.covariance_from.is_none() && modulus.parameters.is_empty());
    let sd = (modulus.peak_95_n[1] - modulus.peak_n) / czm_fit::analysis::Z_95;
    assert!(
        (sd - sd_modulus.abs()).abs() < 1e-9 * modulus.peak_n,
        "{sd} against {sd_modulus}"
    );
    let both = band_of(SimulateJob {
        params: vec![fit.clone()],
        band: true,
        modulus_sd: Some(sd_e),
        ..job.clone()
    });
    let sd_both = (both.peak_95_n[1] - both.peak_n) / czm_fit::analysis::Z_95;
    assert!((sd_both - sd_law.hypot(sd)).abs() < 1e-9 * both.peak_n, "{sd_both}");
    // refusals
    let refused = |job: SimulateJob| workflow::simulate(&job).unwrap_err().to_string();
    let e = refused(SimulateJob {
        band: true,
        ..job.clone()
    });
    assert!(e.contains("--band") && e.contains("none"), "{e}");
    for bad in [0.7, 0.0] {
        let e = refused(SimulateJob {
            band: true,
            modulus_sd: Some(bad),
            ..job.clone()
        });
        assert!(e.contains("0 < σ_E ≤ 0.5"), "{e}");
    }
    let e = refused(SimulateJob {
        modulus_sd: Some(0.05),
        ..job.clone()
    });
    assert!(e.contains("with --band"), "{e}");
    let e = refused(SimulateJob {
        params: vec![fit_of("tau_bridge", "other.json")],
        band: true,
        ..job.clone()
    });
    assert!(e.contains("'tau_bridge'") && e.contains("the law's parameters"), "{e}");
}

/// `--replicates`: three fits of single specimens (τ_cr × 0.9, 1, 1.1 with the arm modulus
/// × 0.97, 1, 1.03) run on the config with their own laws and moduli, each peak that of the
/// config run with that τ_cr and modulus; without another source the peak's interval is the
/// prediction interval P ± t₀.₉₇₅(2) s √(1 + 1/3) of Student's t for two degrees of freedom
/// (4.303, in closed form), s the sample sd of their peaks. One replicate, replicates with
/// their own moduli and --modulus-sd, a joint fit as a replicate, and replicates without
/// --band are refused by name.
#[test]
fn replicates_make_the_band_a_prediction_interval_for_another_specimen() {
    let dir = scratch("replicates");
    let (cfg, path) = coarse_paper_config(&dir.0);
    let c = &cfg.cohesive;
    let (tau, g_ic, k0, e1) = (c.tau_mpa, c.g_ic_n_per_mm, c.k0_n_per_mm3, cfg.adherend.axial_modulus());
    let factors = [(0.9, 0.97), (1.0, 1.0), (1.1, 1.03)];
    let replicate = |name: &str, (f_tau, f_e): (f64, f64), joint: &str| {
        let fit = dir.0.join(name);
        let text = format!(
            r#"{{"inputs": {{"adherend_modulus_mpa": {}{joint}}}, "fitted_law": {{"law": "bilinear",
                "parameters": {{"k0_i": {k0}, "tau_i": {}, "g_ic": {g_ic}}}}}}}"#,
            f_e * e1,
            f_tau * tau
        );
        std::fs::write(&fit, text).unwrap();
        fit
    };
    let fits: Vec<PathBuf> = (factors.iter().enumerate())
        .map(|(i, &f)| replicate(&format!("fit-{i}.json"), f, ""))
        .collect();
    let job = SimulateJob {
        config: path.clone(),
        model: ForwardKind::Beam,
        band: true,
        replicates: fits.clone(),
        ..SimulateJob::default()
    };
    let sim = workflow::simulate(&job).unwrap();
    let band = sim.summary.band.clone().unwrap();
    let replicates = band.replicates.clone().unwrap();
    assert_eq!(sim.replicate_curves.len(), 3);
    // each replicate's peak is the config's run with its τ_cr and modulus
    for (k, &(f_tau, f_e)) in factors.iter().enumerate() {
        let mut c = cfg.clone();
        c.adherend = c.adherend.with_axial_modulus(f_e * e1);
        let p = dir.0.join(format!("replicate-{k}.toml"));
        std::fs::write(&p, toml::to_string(&c).unwrap()).unwrap();
        let alone = workflow::simulate(&SimulateJob {
            config: p,
            tau: Some(f_tau * tau),
            model: ForwardKind::Beam,
            ..SimulateJob::default()
        })
        .unwrap()
        .summary
        .peak_load_n;
        assert!(
            (replicates.peak_n[k] - alone).abs() < 1e-9 * alone,
            "{k}: {} against {alone}",
            replicates.peak_n[k]
        );
        assert!((replicates.adherend_modulus_mpa[k] - f_e * e1).abs() < 1e-9 * e1);
    }
    let peaks = &replicates.peak_n;
    let mean = peaks.iter().sum::<f64>() / 3.0;
    let s = (peaks.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let t2 = 0.95 * (2.0 / (1.0 - 0.95f64 * 0.95)).sqrt();
    let half = t2 * s * (4.0f64 / 3.0).sqrt();
    println!("replicate peaks {peaks:?}: ± {half:.3} N about {:.3} N", band.peak_n);
    assert!(s > 0.01 * mean, "the replicates scatter: {s}");
    assert!((band.peak_factor_95 - t2).abs() < 1e-9, "{}", band.peak_factor_95);
    assert!((band.peak_95_n[0] - (band.peak_n - half)).abs() < 1e-9 * band.peak_n);
    assert!((band.peak_95_n[1] - (band.peak_n + half)).abs() < 1e-9 * band.peak_n);
    assert!(band.scope.contains("prediction interval"), "{}", band.scope);
    // refusals
    let refused = |job: SimulateJob| workflow::simulate(&job).unwrap_err().to_string();
    let e = refused(SimulateJob {
        replicates: fits[..1].to_vec(),
        ..job.clone()
    });
    assert!(e.contains("--replicates") && e.contains("two fits or more"), "{e}");
    let e = refused(SimulateJob {
        modulus_sd: Some(0.05),
        ..job.clone()
    });
    assert!(e.contains("--modulus-sd") && e.contains("share one arm modulus"), "{e}");
    let joint = replicate("joint.json", (1.0, 1.0), r#", "joint_records": [{}, {}]"#);
    let e = refused(SimulateJob {
        replicates: vec![fits[0].clone(), joint],
        ..job.clone()
    });
    assert!(e.contains("joint fit of 2 records"), "{e}");
    let e = refused(SimulateJob {
        band: false,
        ..job.clone()
    });
    assert!(e.contains("with --band"), "{e}");
}

/// The shipped synthetic mode II record (`experiments/mode2_a80_synthetic.csv`: the model's
/// curve at τ_II = 40 MPa with 1.5 % relative load noise, `scripts/make_mode2_experiment.py`)
/// is today's model's curve within its noise. `simulate --reference` compares it along δ₁
/// (the opening δ₁ + δ₂ stays zero in pure mode II; it compared nothing, E_f NaN), and E_f is
/// at most the noise σ = 0.015: independent relative noise, interpolated linearly between
/// samples, has an RMS of at most σ (measured 0.0119). The record made before the square
/// particles of the paper's configs gave 0.0174, and its fit τ_II 61 MPa with the truth
/// outside the interval.
#[test]
fn the_shipped_mode_ii_record_is_the_models_curve_within_its_noise() {
    let sim = workflow::simulate(&SimulateJob {
        config: repo("configs/mode2_a80.toml"),
        reference: Some(repo("experiments/mode2_a80_synthetic.csv")),
        ..SimulateJob::default()
    })
    .unwrap();
    assert_eq!(sim.summary.abscissa, czm_fit::solver::Abscissa::TopArm);
    let r = sim.against_reference.unwrap();
    assert!(r.e_f <= 0.015, "E_f {} above the record's noise", r.e_f);
    assert!(r.compared_mm[0] < 0.1 && r.compared_mm[1] > 8.5, "{:?}", r.compared_mm);
}

/// `--calibrate modulus` with K₀ fitted on the shipped synthetic record: the modulus and K₀
/// both set the initial compliance, and each pass's fitted K₀ moves the next calibration's
/// modulus (70 000 → 76 862 MPa, K₀ 2598 → 1664 → 1399 N/mm³); after the last pass the fit
/// says that they did not settle (it said nothing, and its K₀ was extrapolated).
#[test]
fn a_calibration_that_does_not_settle_with_the_fitted_k0_says_so() {
    let run = workflow::fit(
        &FitJob {
            calibrate: Some(czm_fit::analysis::CalibrationTarget::Modulus),
            // at λ = 1 (at 0.5 the passes settle since E_p compares like with like)
            lambda: 1.0,
            ..FitJob::new(repo("experiments/mode1.csv"), ForwardKind::Beam)
        },
        &Silent,
    )
    .unwrap();
    assert!(
        run.warnings
            .iter()
            .any(|w| w.contains("--calibrate did not settle in 3 passes")),
        "{:?}",
        run.warnings
    );
}

/// Options that would be silently overruled are refused by name: G_Ic from a reduce summary
/// and fixed at once (the fixed value won), and the T-stress of the beam model (it has none;
/// the flag was dropped).
#[test]
fn options_that_would_be_overruled_are_refused() {
    let e = workflow::fit(
        &FitJob {
            gic_from: Some(PathBuf::from("summary.json")),
            fixed: vec!["gc=0.5".parse().unwrap()],
            ..FitJob::new(repo("experiments/mode1.csv"), ForwardKind::Beam)
        },
        &Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("--gic-from") && e.contains("--fix gc"), "{e}");
    let e = workflow::simulate(&SimulateJob {
        config: repo("configs/paper_mode1_a50.toml"),
        model: ForwardKind::Beam,
        t_stress: true,
        ..SimulateJob::default()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("--t-stress") && e.contains("SSPH"), "{e}");
}

/// What `simulate` takes from other files and could take wrongly says so: a second mode I
/// `--params` is refused (it replaced the first without a word), a law fitted at another arm
/// modulus than the config's is run with a warning (`--params` applies the law, not the
/// modulus), and a reference whose first crack length is not the config's a₀ is compared
/// with a warning (a config copied from another specimen).
#[test]
fn simulate_says_what_its_inputs_disagree_on() {
    let dir = scratch("disagree");
    let fit = repo("results/fit-mode1-l0.5/fit.json");
    let beam = |config: PathBuf, params: Vec<PathBuf>, reference: Option<PathBuf>| SimulateJob {
        config,
        params,
        reference,
        model: ForwardKind::Beam,
        ..SimulateJob::default()
    };
    let paper = repo("configs/paper_mode1_a50.toml");
    let e = workflow::simulate(&beam(paper.clone(), vec![fit.clone(), fit.clone()], None))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("at most one fit of each mode") && e.contains("2 mode I fit.jsons"),
        "{e}"
    );
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&fit).unwrap()).unwrap();
    json["inputs"]["adherend_modulus_mpa"] = 80_000.0.into();
    let stiffer = dir.0.join("fit.json");
    std::fs::write(&stiffer, json.to_string()).unwrap();
    let sim = workflow::simulate(&beam(paper.clone(), vec![stiffer], None)).unwrap();
    assert!(
        sim.summary
            .warnings
            .iter()
            .any(|w| w.contains("fitted at an arm modulus of 80000 MPa")),
        "{:?}",
        sim.summary.warnings
    );
    assert!(workflow::simulate(&beam(paper.clone(), vec![fit], None))
        .unwrap()
        .summary
        .warnings
        .is_empty());
    // the a = 50 mm reference against a config of a₀ = 51 mm
    let mut cfg = czm_fit::io::read_dcb_config(&paper).unwrap();
    cfg.specimen.crack_length_mm = 51.0;
    let moved = dir.0.join("a51.toml");
    std::fs::write(&moved, toml::to_string(&cfg).unwrap()).unwrap();
    let reference = repo("tests/fixtures/paper_mode1_a50_reference.csv");
    let warned = |config: PathBuf| {
        let sim = workflow::simulate(&beam(config, vec![], Some(reference.clone()))).unwrap();
        let w = sim.summary.plausibility.map(|p| p.warnings).unwrap_or_default();
        w.iter().any(|w| w.contains("first crack length is 50.00 mm"))
    };
    assert!(warned(moved));
    assert!(!warned(paper), "the record's own a₀");
}
