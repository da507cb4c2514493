//! The Gauss–Newton refinement, the uncertainty, fixed parameters and priors of a fit
//! (issue 14): records made by czm-fit's own coarse model (synthetic, noise-free or with
//! seeded noise), so that the truth is known and the model describes the record exactly.
use czm_fit::doe::{
    fit, with_noise, FitOptions, ForwardModel, ModeIForward, ParamVector, Prior, Refinement, Region, RunCache, Target,
    TargetCurve,
};
use czm_fit::par::Par;
use czm_fit::specimen::DcbConfig;
use czm_fit::workflow::{self, FitJob, ForwardKind, Silent};

mod common;
use common::{repo, scratch};

/// The paper specimen on a coarse (fast) discretization.
fn coarse_config() -> DcbConfig {
    let mut cfg = czm_fit::io::read_dcb_config(&repo("configs/paper_mode1_a50.toml")).unwrap();
    cfg.discretization.adherend = [2.0, 2.0];
    cfg.discretization.crack_path_dx = Some(2.0);
    cfg.discretization.cohesive = 0.5;
    cfg.loading.steps = 100;
    cfg.loading.max_opening_mm = 3.05;
    cfg
}

fn coarse_model() -> ModeIForward {
    ModeIForward::ssph(&coarse_config(), Par::default()).unwrap()
}

/// The model's curve at (τ, K₀) at 200 even openings, with relative noise `sigma` (seeded).
fn record(model: &ModeIForward, tau: f64, k0: f64, sigma: f64, seed: u64) -> TargetCurve {
    let c = model.simulate(&ParamVector::tau_k0(tau, k0)).unwrap();
    let pts: Vec<(f64, f64)> = (1..=200)
        .map(|i| 0.015 * i as f64)
        .map(|d| (d, c.load_at(d).unwrap()))
        .collect();
    TargetCurve::new(with_noise(&pts, sigma, seed)).unwrap()
}

fn paper_region() -> Region {
    Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap()
}

/// Noise-free data of the model itself: Gauss–Newton lands on the truth to the accuracy of
/// its finite-difference sensitivities (0.1 % in τ_cr, 1 % in K₀ along its flat valley),
/// agrees with Nelder–Mead on the same objective to 0.2 % in τ_cr, and costs fewer runs.
#[test]
fn gauss_newton_recovers_the_truth_and_agrees_with_nelder_mead() {
    let model = coarse_model();
    let (tau, k0) = (12.3, 2600.0);
    let exp = record(&model, tau, k0, 0.0, 0);
    let targets = [Target {
        model: &model,
        exp: &exp,
    }];
    let opts = FitOptions::new(paper_region());
    let gn = fit(&targets, 0.5, &opts, &RunCache::default(), &|| {}).unwrap();
    let nm_opts = FitOptions {
        refinement: Refinement::NelderMead,
        uncertainty: false,
        ..opts
    };
    let nm = fit(&targets, 0.5, &nm_opts, &RunCache::default(), &|| {}).unwrap();
    let (g, n) = (&gn.refined.params, &nm.refined.params);
    println!(
        "GN {} ({} runs, {:?}); NM {} ({} runs)",
        g.describe(),
        gn.forward_runs,
        gn.gauss_newton,
        n.describe(),
        nm.forward_runs
    );
    assert!((g.values[0] / tau - 1.0).abs() < 1e-3, "τ {}", g.values[0]);
    assert!((g.values[1] / k0 - 1.0).abs() < 1e-2, "K₀ {}", g.values[1]);
    assert!((g.values[0] / n.values[0] - 1.0).abs() < 2e-3);
    assert!(gn.gauss_newton.as_ref().is_some_and(|r| r.converged));
    assert!(gn.forward_runs < nm.forward_runs);
    // noise-free: the likelihood's noise is the model's own jitter, far below a newton
    let u = gn.uncertainty.as_ref().unwrap();
    assert!(u.basis.records[0].sigma_n < 0.1, "σ {}", u.basis.records[0].sigma_n);
}

/// 1.5 % multiplicative noise on the model's own curve (one seeded realization): both 95 %
/// intervals contain the truth, τ_cr's profile interval is about ±1.96 standard errors
/// (the likelihood is nearly quadratic in ln τ_cr), σ is about the noise's RMS, and the
/// correlation lies in [−1, 1].
#[test]
fn the_intervals_of_a_noisy_record_contain_the_truth() {
    let model = coarse_model();
    let (tau, k0) = (11.6, 2940.0);
    let exp = record(&model, tau, k0, 0.015, 20140201);
    let targets = [Target {
        model: &model,
        exp: &exp,
    }];
    let r = fit(
        &targets,
        0.5,
        &FitOptions::new(paper_region()),
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    let u = r.uncertainty.as_ref().unwrap();
    println!("{u:#?}");
    let t = &u.parameters["tau_i"];
    let k = &u.parameters["k0_i"];
    let [tl, th] = t.profile_95.map(|v| v.expect("τ_cr bounded on both sides"));
    assert!(tl < tau && tau < th, "τ_cr {tau} outside [{tl}, {th}]");
    assert!(k.profile_95[0].is_some_and(|l| l < k0), "{:?}", k.profile_95);
    assert!(k.profile_95[1].is_none_or(|h| h > k0), "{:?}", k.profile_95);
    let half = 0.5 * (th - tl);
    assert!(
        (half / (1.96 * t.std_error) - 1.0).abs() < 0.3,
        "half-width {half} against 1.96 × {}",
        t.std_error
    );
    // the noise's RMS: 1.5 % of the record's RMS load
    let rms = 0.015 * (exp.points.iter().map(|p| p.1 * p.1).sum::<f64>() / exp.points.len() as f64).sqrt();
    let sigma = u.basis.records[0].sigma_n;
    assert!((sigma / rms - 1.0).abs() < 0.2, "σ {sigma} against {rms}");
    // the record's noise is multiplicative: the variance function finds its relative part
    let (abs, rel) = (u.basis.records[0].noise_absolute_n, u.basis.records[0].noise_relative);
    assert!(
        (rel / 0.015 - 1.0).abs() < 0.2 && abs < 0.2 * rms,
        "absolute {abs} N, relative {rel}"
    );
    let c = u.basis.correlation[0][1];
    assert!(c.abs() <= 1.0 && (u.basis.correlation[0][0] - 1.0).abs() < 1e-9);
    assert!(u.parameters.values().all(|p| !p.verdict.is_empty()));
    // the likelihood is linearized at its own centre (to RECENTRE_TOLERANCE standard errors,
    // from the λ = 0.5 estimate E_p pulls off it): τ_cr's nearly quadratic profile is then
    // symmetric in ln τ_cr about that centre, to the same tolerance
    let centre = u.basis.centre["tau_i"];
    let se_log = t.std_error / t.estimate;
    let offset = ((tl * th).sqrt() / centre).ln().abs() / se_log;
    println!(
        "{} linearization(s) at the centre, {} profile runs; interval midpoint {offset:.2} standard errors from it",
        u.basis.centre_linearizations, u.basis.profile_runs
    );
    assert!(
        offset <= czm_fit::doe::RECENTRE_TOLERANCE,
        "τ_cr's interval [{tl}, {th}] is centred {offset:.2} standard errors off the likelihood's centre {centre}"
    );
}

/// A joint fit of two records of different a₀ (made by the model, 1.5 % noise each): every
/// record has its own E_f and noise, the mean of the records' E_f is the joint E_f, the
/// truth lies in both joint 95 % intervals, and the joint interval of K₀ is no wider than
/// that of either record alone (each adds information to the same likelihood).
#[test]
fn a_joint_fit_of_two_crack_lengths_narrows_the_interval() {
    let (tau, k0) = (11.6, 2940.0);
    let a50 = coarse_model();
    let mut cfg = coarse_config();
    cfg.specimen.crack_length_mm = 40.0;
    let a40 = ModeIForward::ssph(&cfg, Par::default()).unwrap();
    let (a, b) = (record(&a50, tau, k0, 0.015, 7), record(&a40, tau, k0, 0.015, 8));
    let opts = FitOptions::new(paper_region());
    let cache = RunCache::default();
    let width = |targets: &[Target]| {
        let r = fit(targets, 0.5, &opts, &cache, &|| {}).unwrap();
        let k = r.uncertainty.as_ref().unwrap().parameters["k0_i"].profile_95;
        let w = k[1].unwrap_or(10.0 * k0).ln() - k[0].unwrap_or(k0 / 10.0).ln();
        (r, w)
    };
    let (ra, wa) = width(&[Target { model: &a50, exp: &a }]);
    let (rb, wb) = width(&[Target { model: &a40, exp: &b }]);
    let (joint, wj) = width(&[Target { model: &a50, exp: &a }, Target { model: &a40, exp: &b }]);
    let u = joint.uncertainty.as_ref().unwrap();
    println!(
        "K₀ interval widths (ln): a₀ 50 {wa:.3} ({}), a₀ 40 {wb:.3} ({}), joint {wj:.3} ({}); joint τ {:?}, K₀ {:?}",
        ra.refined.params.describe(),
        rb.refined.params.describe(),
        joint.refined.params.describe(),
        u.parameters["tau_i"].profile_95,
        u.parameters["k0_i"].profile_95,
    );
    assert_eq!(joint.records, 2);
    assert_eq!(joint.refined.per_record.len(), 2);
    assert_eq!(u.basis.records.len(), 2);
    let mean_e_f = 0.5 * (joint.refined.per_record[0].e_f + joint.refined.per_record[1].e_f);
    assert!((mean_e_f - joint.refined.e_f).abs() < 1e-12);
    for (name, truth) in [("tau_i", tau), ("k0_i", k0)] {
        let [lo, hi] = u.parameters[name].profile_95;
        assert!(
            lo.is_none_or(|l| l < truth) && hi.is_none_or(|h| h > truth),
            "{name} {truth} outside {lo:?}–{hi:?}"
        );
    }
    assert!(wj <= wa.min(wb) * 1.05, "joint {wj} against {wa}, {wb}");
    // records of one law agree: Q within its 0.99 quantile
    let agreement = u.basis.record_agreement.as_ref().unwrap();
    println!("record agreement of one law: {agreement:?}");
    assert_eq!(agreement.degrees_of_freedom, 2);
    assert!(!agreement.disagree(), "{agreement:?}");
    assert!(ra.uncertainty.as_ref().unwrap().basis.record_agreement.is_none());
}

/// Records of two laws (τ_cr 11.6 and 9 MPa, 1.5 % noise) fitted jointly: the compromise's
/// intervals hold neither truth, and the agreement test says the records do not share one
/// law, each record's own estimate near its truth (linearized at the joint centre: within
/// 10 %).
#[test]
fn records_of_two_laws_fitted_jointly_are_found_to_disagree() {
    let k0 = 2940.0;
    let a50 = coarse_model();
    let mut cfg = coarse_config();
    cfg.specimen.crack_length_mm = 40.0;
    let a40 = ModeIForward::ssph(&cfg, Par::default()).unwrap();
    let (a, b) = (record(&a50, 11.6, k0, 0.015, 7), record(&a40, 9.0, k0, 0.015, 8));
    let opts = FitOptions::new(paper_region());
    let joint = fit(
        &[Target { model: &a50, exp: &a }, Target { model: &a40, exp: &b }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    let agreement = joint
        .uncertainty
        .as_ref()
        .unwrap()
        .basis
        .record_agreement
        .clone()
        .unwrap();
    println!("two laws: joint {}, {agreement:?}", joint.refined.params.describe());
    assert!(agreement.disagree(), "{agreement:?}");
    let own_tau = |m: usize| agreement.per_record[m]["tau_i"];
    assert!((own_tau(0) / 11.6 - 1.0).abs() < 0.1, "{agreement:?}");
    assert!((own_tau(1) / 9.0 - 1.0).abs() < 0.1, "{agreement:?}");
}

/// The 0.99 quantiles of χ² against the tabulated ones: exact at ν = 1, 2; Wilson–Hilferty
/// beyond, whose relative error falls from 0.2 % at ν = 3 (0.3 % allowed).
#[test]
fn chi_square_quantiles_at_0_99() {
    for (nu, exact) in [(1, 6.6349), (2, 9.2103), (3, 11.3449), (4, 13.2767), (10, 23.2093)] {
        let q = czm_fit::doe::chi2_99(nu);
        assert!((q / exact - 1.0).abs() < 3e-3, "ν {nu}: {q} against {exact}");
    }
}

/// A tight prior on K₀ (s = 0.02) pulls the refined K₀ to within a few per cent of its
/// median and narrows K₀'s interval to about the prior's ±1.96 s; a prior with zero width,
/// one on a parameter that is not fitted, or one with Nelder–Mead is refused.
#[test]
fn a_prior_pulls_the_estimate_and_bad_priors_are_refused() {
    let model = coarse_model();
    let exp = record(&model, 11.6, 2940.0, 0.015, 3);
    let targets = [Target {
        model: &model,
        exp: &exp,
    }];
    let prior = Prior {
        name: "k0_i".into(),
        median: 2000.0,
        sd_log: 0.02,
    };
    let opts = FitOptions {
        priors: vec![prior.clone()],
        ..FitOptions::new(paper_region())
    };
    let r = fit(&targets, 0.5, &opts, &RunCache::default(), &|| {}).unwrap();
    let k0 = r.refined.params.values[1];
    let u = r.uncertainty.as_ref().unwrap();
    let [lo, hi] = u.parameters["k0_i"].profile_95.map(Option::unwrap);
    println!("K₀ {k0} in [{lo}, {hi}], {:?}", r.gauss_newton);
    assert!((k0 / 2000.0 - 1.0).abs() < 0.05, "K₀ {k0}");
    assert!((hi / lo).ln() < 4.0 * 1.96 * 0.02, "[{lo}, {hi}]");
    assert!(u.basis.priors.contains_key("k0_i"));
    for (bad, says) in [
        (
            Prior {
                sd_log: 0.0,
                ..prior.clone()
            },
            "zero width",
        ),
        (
            Prior {
                name: "g_ic".into(),
                ..prior.clone()
            },
            "a prior on a fitted parameter",
        ),
    ] {
        let o = FitOptions {
            priors: vec![bad],
            ..FitOptions::new(paper_region())
        };
        let e = fit(&targets, 0.5, &o, &RunCache::default(), &|| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{e}");
    }
    let nm = FitOptions {
        refinement: Refinement::NelderMead,
        ..opts
    };
    let e = fit(&targets, 0.5, &nm, &RunCache::default(), &|| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("gauss-newton with priors"), "{e}");
}

/// `--fix k0_i=…` fits τ_cr alone (no response surface), says so, and reports only τ_cr's
/// uncertainty with K₀ listed as fixed in the inputs; a fixed value where the law cannot
/// exist, both parameters fixed, or an unknown name are refused before any run.
#[test]
fn a_fixed_parameter_is_left_out_of_the_fit_and_bad_fixes_are_refused() {
    let dir = scratch("fix");
    let exp = repo("experiments/mode1.csv");
    let job = FitJob {
        fixed: vec!["k0=2940".parse().unwrap()],
        discretization_error: false,
        ..FitJob::new(exp.clone(), ForwardKind::Beam)
    };
    let run = workflow::fit(&job, &Silent).unwrap();
    let r = &run.result;
    assert_eq!(r.factors, ["tau_i"]);
    assert!(r.stages.is_empty() && r.notes.iter().any(|n| n.contains("one factor (tau_i)")));
    let u = r.uncertainty.as_ref().unwrap();
    assert_eq!(u.parameters.keys().map(String::as_str).collect::<Vec<_>>(), ["tau_i"]);
    assert_eq!(run.inputs["fixed"]["k0_i"], 2940.0);
    // the report writes without a surface figure
    let checks = czm_fit::report::FitChecks::of_fit(&run);
    czm_fit::report::write_fit(&dir, &run.exp, "mode1", &checks, r, &run.fitted, &run.inputs).unwrap();
    assert!(dir.join("fit.json").exists() && !dir.join("surface.png").exists());
    // K₀ = 1 N/mm³ with τ_cr at the range's centre 12 MPa: τ² ≥ 2 G_Ic K₀, no bilinear law
    let bad = FitJob {
        fixed: vec!["k0=1".parse().unwrap()],
        ..job.clone()
    };
    let e = workflow::fit(&bad, &Silent).unwrap_err().to_string();
    assert!(
        e.contains("a valid bilinear law") && e.contains("energy is too small"),
        "{e}"
    );
    let both = FitJob {
        fixed: vec!["k0=2940".parse().unwrap(), "tau=11.6".parse().unwrap()],
        ..job.clone()
    };
    let e = workflow::fit(&both, &Silent).unwrap_err().to_string();
    assert!(e.contains("at least one parameter left to fit"), "{e}");
    let unknown = FitJob {
        fixed: vec!["kzero=3".parse().unwrap()],
        ..job
    };
    let e = workflow::fit(&unknown, &Silent).unwrap_err().to_string();
    assert!(e.contains("'kzero'") && e.contains("k0_i, tau_i"), "{e}");
}

/// The joint fit through the workflow (beam model, fast): the shipped a₀ = 50 record and a
/// record of the beam model itself at a₀ = 65 (written to a scratch folder): every record
/// gets its E_f, E_p and checks, `fit.json` lists the second under `joint_records` and the
/// chart shows both; records of another mode or another law are refused before any run.
#[test]
fn joint_fits_report_every_record_and_refuse_mixed_kinds() {
    let dir = scratch("joint");
    let mut cfg = czm_fit::io::read_dcb_config(&repo("configs/paper_mode1_a50.toml")).unwrap();
    cfg.specimen.crack_length_mm = 65.0;
    cfg.loading.max_opening_mm = 3.3;
    let a65 = ModeIForward::beam(&cfg).unwrap();
    let c = a65.simulate(&ParamVector::tau_k0(11.6, 2940.0)).unwrap();
    let mut csv = String::from("displacement_mm,load_N\n");
    for i in 1..=150 {
        let d = 0.02 * i as f64;
        csv.push_str(&format!("{d},{}\n", c.load_at(d).unwrap()));
    }
    let (rec, conf) = (dir.join("a65.csv"), dir.join("a65.toml"));
    std::fs::write(&rec, csv).unwrap();
    std::fs::write(&conf, toml::to_string(&cfg).unwrap()).unwrap();
    let job = FitJob {
        config: Some(repo("configs/paper_mode1_a50.toml")),
        joint: vec![workflow::JointRecord {
            exp: rec.clone(),
            config: Some(conf.clone()),
        }],
        discretization_error: false,
        ..FitJob::new(repo("experiments/mode1.csv"), ForwardKind::Beam)
    };
    let run = workflow::fit(&job, &Silent).unwrap();
    let r = &run.result;
    assert_eq!((r.records, r.refined.per_record.len(), run.joint.len()), (2, 2, 1));
    assert!(run.joint[0].fit_quality.rms_residual_n.is_finite());
    let checks = czm_fit::report::FitChecks::of_fit(&run);
    czm_fit::report::write_fit(&dir, &run.exp, &run.exp_label, &checks, r, &run.fitted, &run.inputs).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap();
    assert_eq!(json["joint_records"][0]["record"], "a65.csv");
    assert!(json["inputs"]["joint_records"][1]["crack_length_mm"] == 65.0);
    assert!(dir.join("record2_curves.csv").exists());
    // another mode: the mixed-mode config of R = −2
    let mixed = FitJob {
        joint: vec![workflow::JointRecord {
            exp: rec.clone(),
            config: Some(repo("configs/mixed_R-2_a80.toml")),
        }],
        skip_plausibility: true,
        ..job.clone()
    };
    let e = workflow::fit(&mixed, &Silent).unwrap_err().to_string();
    assert!(e.contains("joint records of one mode"), "{e}");
    // a sweep of a joint fit is refused
    let e = workflow::sweep(&job, &[0.0, 1.0], &Silent).unwrap_err().to_string();
    assert!(e.contains("one record for this command"), "{e}");
    // the same record twice, by another path: refused (it would narrow the intervals)
    let twice = FitJob {
        joint: vec![workflow::JointRecord {
            exp: repo("experiments/../experiments/mode1.csv"),
            config: None,
        }],
        ..job.clone()
    };
    let e = workflow::fit(&twice, &Silent).unwrap_err().to_string();
    assert!(
        e.contains("each record once") && e.contains("is") && e.contains("again"),
        "{e}"
    );
    // configs that give a parameter that is not fitted two values: refused, naming it
    let mut other_g = cfg.clone();
    other_g.cohesive.g_ic_n_per_mm = 0.42;
    let conf_g = dir.join("a65_g042.toml");
    std::fs::write(&conf_g, toml::to_string(&other_g).unwrap()).unwrap();
    let differing = FitJob {
        joint: vec![workflow::JointRecord {
            exp: rec.clone(),
            config: Some(conf_g),
        }],
        ..job.clone()
    };
    let e = workflow::fit(&differing, &Silent).unwrap_err().to_string();
    assert!(e.contains("g_ic 0.42") && e.contains("0.4663"), "{e}");
}
