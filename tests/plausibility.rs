//! The plausibility checks of the jobs (docs/records.md, docs/identification.md): a record
//! in other units, of another mode or of another specimen is refused before any forward
//! run; `skip_plausibility` runs it with warnings, and the fit then says the model does not
//! describe the record; single-sample spikes in a fitted record are removed and the peak the
//! target sees is that of the record without them. The records are generated here from the
//! shipped synthetic ones.
use std::path::{Path, PathBuf};

use czm_fit::doe::TargetCurve;
use czm_fit::io::read_load_curve;
use czm_fit::reduction::CleaningOptions;
use czm_fit::workflow::{self, FitJob, ForwardKind, GiicSource, K0iiSource, Mode2Job, ParamRange, Silent};

mod common;
use common::{repo, scratch};

/// `experiments/mode1.csv` (§5.1 specimen, a₀ = 50 mm) with each (opening, load) mapped by
/// `change` (row index, opening, load), written to `dir/name`.
fn mode1_variant(dir: &Path, name: &str, change: impl Fn(usize, f64, f64) -> (f64, f64)) -> PathBuf {
    let rows = read_load_curve(&repo("experiments/mode1.csv")).unwrap();
    let mut text = String::from("displacement_mm,load_N\n");
    for (k, (d, p)) in rows.into_iter().enumerate() {
        let (d, p) = change(k, d, p);
        text.push_str(&format!("{d:e},{p:e}\n"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn beam_fit(exp: PathBuf) -> FitJob {
    FitJob::new(exp, ForwardKind::Beam)
}

fn fit_error(job: &FitJob) -> String {
    workflow::fit(job, &Silent).unwrap_err().to_string()
}

#[test]
fn a_record_in_other_units_or_of_another_mode_is_refused_before_any_run() {
    let dir = scratch("refused");
    let metres = mode1_variant(&dir, "metres.csv", |_, d, p| (1e-3 * d, p));
    let e = fit_error(&beam_fit(metres));
    println!("{e}");
    assert!(
        e.contains("metres.csv") && e.contains("ρ = 0.001") && e.contains("opening=COLUMN:m"),
        "{e}"
    );
    assert!(e.contains("--skip-plausibility"), "{e}");
    let kilonewtons = mode1_variant(&dir, "kn.csv", |_, d, p| (d, 1e-3 * p));
    let e = fit_error(&beam_fit(kilonewtons));
    assert!(e.contains("load=COLUMN:kN"), "{e}");
    // the a₀ = 50 mm record against the a₀ = 80 mm specimen
    let job = FitJob {
        config: Some(repo("configs/paper_mode1_a80.toml")),
        ..beam_fit(repo("experiments/mode1.csv"))
    };
    let e = fit_error(&job);
    assert!(e.contains("ρ = 0.3") && e.contains("another specimen"), "{e}");
    // a mode II record to the mode I fit, a mode I record to fit-mode2
    let e = fit_error(&beam_fit(repo("experiments/mode2_a80_synthetic.csv")));
    assert!(
        e.contains("looks like a mode II record") && e.contains("mode I fit"),
        "{e}"
    );
    let mode2 = Mode2Job {
        exp: repo("experiments/mode1.csv"),
        format: Default::default(),
        cleaning: CleaningOptions::default(),
        config: None,
        k0_ii: K0iiSource::Config,
        giic: GiicSource::Config,
        tau_range: ParamRange::new(10.0, 80.0),
        secant_drop: 0.05,
        skip_plausibility: false,
    };
    let e = workflow::fit_mode2(&mode2, &Silent).unwrap_err().to_string();
    assert!(e.contains("looks like a mode I record (one load column, load_N"), "{e}");
    // the search's options are the command line's, not the record's
    for (job, flag) in [
        (
            Mode2Job {
                tau_range: ParamRange::new(80.0, 10.0),
                ..mode2.clone()
            },
            "--tau-range",
        ),
        (
            Mode2Job {
                secant_drop: 0.0,
                ..mode2.clone()
            },
            "--secant-drop",
        ),
    ] {
        let e = workflow::fit_mode2(&job, &Silent).unwrap_err().to_string();
        assert!(e.contains(flag) && !e.contains("mode1.csv"), "{e}");
    }
}

#[test]
fn skipped_checks_run_with_warnings_and_the_fit_says_the_model_misses_the_record() {
    let job = FitJob {
        config: Some(repo("configs/paper_mode1_a80.toml")),
        skip_plausibility: true,
        ..beam_fit(repo("experiments/mode1.csv"))
    };
    let run = workflow::fit(&job, &Silent).unwrap();
    for w in &run.warnings {
        println!("warning: {w}");
    }
    assert!(run.plausibility.skipped);
    assert!(
        run.warnings[0].starts_with("plausibility (skipped): "),
        "{:?}",
        run.warnings
    );
    let q = &run.fit_quality;
    assert!(q.ratio > 3.0, "{q:?}");
    let w = q.warning.as_deref().unwrap();
    assert!(
        w.contains("does not describe the record") && w.contains("modulus"),
        "{w}"
    );
    assert!(run.warnings.iter().any(|x| x == w), "{:?}", run.warnings);
    // the a₀ = 80 model's optimum for the a₀ = 50 record lies far outside the ranges: the
    // EXTRAPOLATION note is among the warnings too
    assert!(
        run.warnings.iter().any(|x| x.starts_with("EXTRAPOLATION")),
        "{:?}",
        run.warnings
    );
}

#[test]
fn spikes_in_a_fitted_record_are_removed_and_the_fit_describes_the_record() {
    let dir = scratch("spikes");
    // a ×10 typo after the peak, a −5 N sample on the loading
    let spiked = mode1_variant(&dir, "spiked.csv", |k, d, p| match k {
        100 => (d, 10.0 * p),
        20 => (d, -5.0),
        _ => (d, p),
    });
    let run = workflow::fit(&beam_fit(spiked), &Silent).unwrap();
    let r = &run.record_cleaning;
    println!("{}", r.summary());
    // lines: the header is line 1, row k is line k + 2
    let lines: Vec<usize> = r.spikes.iter().map(|s| s.line).collect();
    assert_eq!(lines, [22, 102], "{}", r.summary());
    let clean = TargetCurve::new(read_load_curve(&repo("experiments/mode1.csv")).unwrap()).unwrap();
    assert_eq!(run.exp.points.len(), clean.points.len() - 2);
    assert_eq!(
        (run.exp.peak_n, run.exp.raw_peak_n),
        (clean.peak_n, clean.raw_peak_n),
        "the peak the target sees is the record's"
    );
    // the shipped record is the SSPH model with 1.5 % noise: the beam fit is within it
    let q = &run.fit_quality;
    assert!(q.warning.is_none() && q.ratio < 3.0, "{q:?}");
    assert!(run.warnings.is_empty(), "{:?}", run.warnings);
    let c = run.plausibility.compliance.as_ref().unwrap();
    assert!((0.8..=1.25).contains(&c.ratio), "{c:?}");
}
