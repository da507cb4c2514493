//! Stress tests of numerical stability (`czm_fit::bench::stress`): each case either gives a
//! curve within its stated tolerance of its reference run or stops with an error naming
//! what to change. The cases compared with a finest-level run are `#[ignore]`d (about a
//! minute): `cargo test --release --test stress -- --ignored`.
use czm_fit::bench::stress::{run_case, stress_cases, StressCase};
use czm_fit::cohesive::BilinearLaw;
use czm_fit::par::Par;
use czm_fit::solver::{run, Curve};
use czm_fit::specimen::DcbConfig;

fn base() -> DcbConfig {
    toml::from_str(include_str!("../configs/paper_mode1_a50.toml")).unwrap()
}

fn base_curve(cfg: &DcbConfig) -> Curve {
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    run(&cfg.build(Par::default()).unwrap(), &law, &cfg.loading).unwrap()
}

fn check(cases: &[StressCase]) {
    let curve = base_curve(&base());
    let mut failures = Vec::new();
    for c in cases {
        let o = run_case(c, &curve);
        assert!(
            o.error.is_some() || o.peak_load_n.is_finite(),
            "{}: NaN without an error",
            c.what
        );
        if !o.passed {
            failures.push(format!(
                "{} ({}): expected {:?}, got peak {:+.3} %, E_f {:.4}, energy {:.1e}, error {:?}",
                c.name,
                c.what,
                c.expectation,
                100.0 * o.peak_difference,
                o.e_f,
                o.energy_balance_error,
                o.error
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn fast_stress_cases_give_close_curves_or_clear_errors() {
    let cases: Vec<_> = stress_cases(&base()).into_iter().filter(|c| !c.slow()).collect();
    assert!(cases.len() >= 15);
    check(&cases);
}

#[test]
#[ignore = "about a minute: each case is compared with its finest-level run"]
fn slow_stress_cases_match_their_finest_runs() {
    let cases: Vec<_> = stress_cases(&base()).into_iter().filter(|c| c.slow()).collect();
    check(&cases);
}

#[test]
fn a_large_penalty_raises_the_conditioning_warning_and_the_default_does_not() {
    let cfg = base();
    let stats = cfg.build(Par::default()).unwrap().stats();
    assert!(stats.conditioning_warning().is_none(), "{stats:?}");
    assert!(stats.moment_condition_max > 1.0 && stats.moment_condition_max < 1e4);
    let mut stiff = cfg.clone();
    stiff.numerics.get_or_insert_with(Default::default).penalty_factor = 1e6;
    let s = stiff.build(Par::default()).unwrap().stats();
    // the penalty rows scale K by α: κ₁ grows about in proportion (1e4 → 1e6: ×100)
    let ratio = s.system_condition_estimate / stats.system_condition_estimate;
    assert!(ratio > 30.0 && ratio < 300.0, "κ ratio {ratio}");
    assert!(s.conditioning_warning().unwrap().contains("penalty_factor"));
}
