//! Whole-solver verification: patch tests and bimaterial jump function.
#![allow(clippy::needless_range_loop)]
use czm_fit::samples;
use czm_fit::specimen::ExactField;

/// Largest relative error of u and σ against the exact field over a 40×10 sample grid.
fn max_rel_errors(model: &czm_fit::weak_form::ElasticModel, field: &dyn ExactField) -> (f64, f64) {
    let sol = model.solve().unwrap();
    let body = &model.spec().body;
    let plane = model.spec().params.plane;
    let ([x0, x1], [y0, y1]) = (body.x_range(), body.y_range());
    let (mut eu, mut es, mut su, mut ss) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..=40 {
        for j in 0..=10 {
            let x = [x0 + (x1 - x0) * i as f64 / 40.0, y0 + (y1 - y0) * j as f64 / 10.0];
            let f = sol.fields(x).unwrap();
            let (u, s) = (field.displacement(x), field.stress(body, plane, x));
            for k in 0..2 {
                eu = eu.max((f.displacement[k] - u[k]).abs());
                su = su.max(u[k].abs());
            }
            for k in 0..3 {
                es = es.max((f.stress[k] - s[k]).abs());
                ss = ss.max(s[k].abs());
            }
        }
    }
    (eu / su, es / ss)
}

#[test]
fn quadratic_patch_test_is_exact_on_a_regular_grid() {
    let (model, field) = samples::quadratic_patch(11, 9, 0.0).unwrap();
    let (eu, es) = max_rel_errors(&model, &field);
    println!("regular 11×9: max rel err u {eu:.2e}, σ {es:.2e}");
    assert!(eu < 1e-8 && es < 1e-8, "u {eu:e}, σ {es:e}");
}

#[test]
fn quadratic_patch_test_is_exact_on_a_jittered_cloud() {
    let (model, field) = samples::quadratic_patch(11, 9, 0.3).unwrap();
    let (eu, es) = max_rel_errors(&model, &field);
    println!("jittered 11×9: max rel err u {eu:.2e}, σ {es:.2e}");
    assert!(eu < 1e-8 && es < 1e-8, "u {eu:e}, σ {es:e}");
}

/// Bimaterial patch (aluminium on epoxy, stiffness ratio 23): the exact piecewise-linear
/// field under uniform tension normal to the interface and under uniform shear.
fn bimaterial_errors(jump: Option<czm_fit::basis::JumpShape>, s22: f64, s12: f64) -> (f64, f64) {
    use czm_fit::specimen::manufactured_spec;
    use czm_fit::weak_form::{ElasticModel, MlpgParams};
    let case = samples::bimaterial_case(21, 6, 1.0, s22, s12).unwrap();
    let mut params = MlpgParams::default();
    params.approx.jump = jump;
    let model = ElasticModel::build(manufactured_spec(&case, params), czm_fit::par::Par::Seq).unwrap();
    max_rel_errors(&model, case.field.as_ref())
}

#[test]
fn bimaterial_patch_is_exact_with_the_ramp_jump_function() {
    use czm_fit::basis::JumpShape;
    for (name, s22, s12) in [("tension", 10.0, 0.0), ("shear", 0.0, 5.0), ("both", 10.0, 5.0)] {
        let ramp = bimaterial_errors(Some(JumpShape::Ramp), s22, s12);
        let cubic = bimaterial_errors(Some(JumpShape::Cubic { dm_factor: 4.0 }), s22, s12);
        let none = bimaterial_errors(None, s22, s12);
        println!(
            "{name}: ramp u {:.2e} σ {:.2e} | cubic(d_m = 4h) u {:.2e} σ {:.2e} | none u {:.2e} σ {:.2e}",
            ramp.0, ramp.1, cubic.0, cubic.1, none.0, none.1
        );
        assert!(ramp.0 < 1e-6 && ramp.1 < 1e-6, "{name}: ramp {ramp:?}");
        // Without enrichment the kink cannot be represented: errors are orders larger.
        assert!(
            none.0 > 1e3 * ramp.0.max(1e-12) && none.1 > 1e-3,
            "{name}: none {none:?}"
        );
    }
}

/// The patch test with an orthotropic material (the laminate ratios E₁/E₂ = 3.2,
/// E₁/G₁₂ = 8.4 of `samples::LAMINATE`), in both planes, on a regular and a jittered cloud:
/// a complete quadratic field with its constant body force is reproduced to round-off, so
/// the orthotropic D enters the local weak form, the tractions and the body force alike.
#[test]
fn orthotropic_patch_test_is_exact_in_both_planes() {
    use czm_fit::material::Plane;
    use czm_fit::weak_form::MlpgParams;
    for plane in [Plane::Stress, Plane::Strain] {
        for jitter in [0.0, 0.3] {
            let params = MlpgParams {
                plane,
                ..MlpgParams::default()
            };
            let (model, field) = samples::quadratic_patch_of(samples::LAMINATE.into(), params, 11, 9, jitter).unwrap();
            let (eu, es) = max_rel_errors(&model, &field);
            println!("orthotropic {plane:?}, jitter {jitter}: max rel err u {eu:.2e}, σ {es:.2e}");
            assert!(eu < 1e-8 && es < 1e-8, "{plane:?} jitter {jitter}: u {eu:e}, σ {es:e}");
        }
    }
}

/// A.31 with anisotropic layers: a laminate arm (E₁ 19.3 GPa, E₂ 6.11 GPa, G₁₂ 2.29 GPa)
/// on an isotropic epoxy, and on a second laminate with other constants, under uniform
/// tension and shear across the interface: with the ramp jump function the piecewise-linear
/// exact field (traction continuous, strain jumping by D⁺ ≠ D⁻) is reproduced; without it,
/// not.
#[test]
fn orthotropic_bimaterial_patch_is_exact_with_the_ramp_jump_function() {
    use czm_fit::basis::JumpShape;
    use czm_fit::material::{Elastic, Material, Orthotropic, Plane};
    use czm_fit::specimen::manufactured_spec;
    use czm_fit::weak_form::{ElasticModel, MlpgParams};
    let laminate: Material = Orthotropic::new(19_300.0, 6110.0, 2288.0, 0.3).unwrap().into();
    let other: Material = Orthotropic::new(40_000.0, 9000.0, 4500.0, 0.25).unwrap().into();
    let epoxy: Material = Elastic::new(3000.0, 0.3).unwrap().into();
    for (name, materials) in [
        ("laminate on epoxy", [epoxy, laminate]),
        ("laminate on laminate", [laminate, other]),
    ] {
        for (s22, s12) in [(10.0, 0.0), (0.0, 5.0), (10.0, 5.0)] {
            let errors = |jump: Option<JumpShape>| {
                let case = samples::bimaterial_case_of(materials, Plane::Stress, 21, 6, 1.0, s22, s12).unwrap();
                let mut params = MlpgParams {
                    plane: Plane::Stress,
                    ..MlpgParams::default()
                };
                params.approx.jump = jump;
                let model = ElasticModel::build(manufactured_spec(&case, params), Par::Seq).unwrap();
                max_rel_errors(&model, case.field.as_ref())
            };
            let (ramp, none) = (errors(Some(JumpShape::Ramp)), errors(None));
            println!(
                "{name}, σ₂₂ {s22}, σ₁₂ {s12}: ramp u {:.2e} σ {:.2e} | none u {:.2e} σ {:.2e}",
                ramp.0, ramp.1, none.0, none.1
            );
            assert!(ramp.0 < 1e-6 && ramp.1 < 1e-6, "{name} ({s22}, {s12}): ramp {ramp:?}");
            assert!(none.1 > 1e-3, "{name} ({s22}, {s12}): none {none:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Cohesive zone and DCB forward model (§4.2, §4.3, §5.1)
// ---------------------------------------------------------------------------------------

use czm_fit::analysis::{curve_mixity, tip_mixity_deg, GROWTH_WINDOW_MM};
use czm_fit::cohesive::BilinearLaw;
use czm_fit::par::Par;
use czm_fit::reduction::mixity_deg;
use czm_fit::solver::{relative_load_misfit, run, SteppingParams};

fn config(path: &str) -> czm_fit::specimen::DcbConfig {
    czm_fit::io::read_dcb_config(std::path::Path::new(path)).unwrap()
}

fn reference(path: &str) -> Vec<(f64, f64)> {
    czm_fit::io::read_load_curve(std::path::Path::new(path)).unwrap()
}

/// §4.2: the reaction per unit area follows the exact bilinear law through the whole
/// softening branch. The blocks' exact field is linear in x₂, so the MLPG part is exact
/// (patch test) and the error is the cohesive coupling's own: Newton tolerance 1e-9 and
/// round-off, far below the paper's 4.1e-5 / 6.3e-5.
/// The same against a clamped rigid base (`Coupling::RigidBase`: δ = u of the one block).
#[test]
fn cohesive_patch_test_follows_the_law() {
    for (mode, rigid) in [(1u8, false), (2, false), (1, true), (2, true)] {
        let r = if rigid {
            czm_fit::verify::run_cohesive_patch_on_rigid_base(mode, 120, Par::default()).unwrap()
        } else {
            czm_fit::verify::run_cohesive_patch(mode, 120, Par::default()).unwrap()
        };
        assert!(
            r.max_rel_error <= 1e-6,
            "mode {mode}, rigid base {rigid}: {:e}",
            r.max_rel_error
        );
        // the run went through onset, softening and complete failure
        let peak = r.traction_mpa.iter().cloned().fold(0.0, f64::max);
        assert!((peak - 5.0).abs() < 0.05, "peak traction {peak}");
        assert!(
            r.traction_mpa.last().unwrap().abs() < 1e-6 * 5.0,
            "{:?}",
            r.traction_mpa.last()
        );
    }
}

/// §4.3 against the independent FE reference (synthetic, ../shared/data) on the config's own
/// square particles (1, 1, 0.1): peak within 0.1 % and E_f within 0.002 (issue 13's targets;
/// the reference's peak changed by less than 0.01 % between its last two meshes, a tenth of
/// the tolerance, so what is measured is the forward model's error: −0.07 %, E_f 0.0008),
/// energy balance within 1 %.
#[test]
fn pirondi_matches_the_independent_reference() {
    let cfg = config("configs/pirondi.toml");
    let reference = reference("experiments/pirondi_reference.csv");
    let runs =
        czm_fit::verify::run_distributions(&cfg, &[[1.0, 1.0, 0.1]], &reference, Par::default(), &|| {}).unwrap();
    let r = &runs[0];
    println!(
        "Pirondi d1: peak {:.2} N ({:+.3} %), E_f {:.4}, energy {:.2e}",
        r.peak_load_n,
        100.0 * r.rel_err_peak_vs_reference,
        r.e_f_vs_reference,
        r.energy_balance_error
    );
    assert!(r.rel_err_peak_vs_reference.abs() <= 1e-3);
    assert!(r.e_f_vs_reference <= 2e-3);
    assert!(r.energy_balance_error < 0.01);
}

/// §5.1 paper specimen, zero thickness, τ = 11.6, K₀ = 2940, G_Ic = 0.4663, on the shipped
/// square particles: peak within 0.1 % and E_f within 0.002 of the converged reference
/// (issue 13's targets; its peak changed by less than 0.01 % between its last two meshes, a
/// tenth of the tolerance: measured −0.08 %, E_f 0.0008, where the previous 2:1 particles gave
/// +0.40 %, E_f 0.0038), initial slope within 1 % (the soft interface adds compliance: Δ ≈
/// 11.9 mm), energy balance within 1 %; a second parameter set on the same setup reproduces
/// a fresh build exactly.
#[test]
fn paper_specimen_matches_the_reference_and_reuses_its_setup() {
    let cfg = config("configs/paper_mode1_a50.toml");
    let reference = reference("experiments/paper_mode1_a50_reference.csv");
    let model = cfg.build(Par::default()).unwrap();
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let curve = run(&model, &law, &cfg.loading).unwrap();
    let p_ref = reference.iter().map(|p| p.1).fold(0.0, f64::max);
    let peak = curve.peak().unwrap().load_n;
    let slope = curve.points[1].load_n / curve.points[1].opening_mm;
    let slope_ref = reference[1].1 / reference[1].0;
    let e_f = relative_load_misfit(&reference, &curve, 100).unwrap();
    println!(
        "paper a0=50: peak {peak:.2} N vs {p_ref:.2}, slope {slope:.1} vs {slope_ref:.1}, E_f {e_f:.4}, energy {:.2e}",
        curve.energy_balance_error()
    );
    assert!((peak / p_ref - 1.0).abs() <= 1e-3);
    assert!(e_f <= 2e-3);
    assert!(curve.energy_balance_error() < 0.01);
    // the first step is still linear only if it is below onset; check on a tiny opening
    let tiny = SteppingParams::new(0.0075, 2);
    let linear = run(&model, &law, &tiny).unwrap();
    let s = linear.points[1].load_n / linear.points[1].opening_mm;
    assert!((s / slope_ref - 1.0).abs() < 0.01, "initial slope {s} vs {slope_ref}");
    let _ = slope;
    // reuse: other parameters, then the original again, on the same setup
    let mut p = cfg.cohesive_params();
    p.tau_i = 15.0;
    p.k0_i = 2000.0;
    let other = run(&model, &BilinearLaw::new(p).unwrap(), &cfg.loading).unwrap();
    assert!(other.peak().unwrap().load_n > peak);
    let again = run(&model, &law, &cfg.loading).unwrap();
    let key = |c: &czm_fit::solver::Curve| -> Vec<[f64; 4]> {
        c.points
            .iter()
            .map(|p| [p.opening_mm, p.load_n, p.crack_length_mm, p.dissipated_nmm])
            .collect()
    };
    assert_eq!(
        key(&again),
        key(&curve),
        "a second run on the same setup must reproduce the first bit for bit"
    );
}

/// Other crack lengths of the same specimen (a₀ = 65 and 110, `../shared/data/joint`, not
/// used to choose the discretization): the shipped paper config at that a₀, loaded over the
/// reference's range at its step density, within 0.13 % in peak (the 0.1 % target plus the
/// 0.03 % to which these references are converged, their README) and E_f within 0.002.
/// Measured −0.06 % and −0.05 % (E_f 0.0008, 0.0007). Skipped when `../shared` is absent.
#[test]
fn other_crack_lengths_match_the_joint_references() {
    let dir = std::path::Path::new("../shared/data/joint");
    if !dir.is_dir() {
        eprintln!(
            "skipped: {} is absent (the shared references are not part of a clone)",
            dir.display()
        );
        return;
    }
    let base = config("configs/paper_mode1_a50.toml");
    for a0 in [65, 110] {
        let reference = czm_fit::io::read_load_curve(&dir.join(format!("mode1_a{a0}_reference.csv"))).unwrap();
        let mut cfg = base.clone();
        cfg.specimen.crack_length_mm = f64::from(a0);
        let cfg = cfg.covering(reference.last().unwrap().0);
        let curve = run(
            &cfg.build(Par::default()).unwrap(),
            &BilinearLaw::new(cfg.cohesive_params()).unwrap(),
            &cfg.loading,
        )
        .unwrap();
        let p_ref = reference.iter().map(|p| p.1).fold(0.0, f64::max);
        let error = curve.peak().unwrap().load_n / p_ref - 1.0;
        let e_f = relative_load_misfit(&reference, &curve, 100).unwrap();
        println!("a0 = {a0}: peak {:+.3} %, E_f {e_f:.4}", 100.0 * error);
        assert!(error.abs() <= 1.3e-3, "a0 = {a0}: peak error {error:e}");
        assert!(e_f <= 2e-3, "a0 = {a0}: E_f {e_f}");
        assert!(curve.energy_balance_error() < 0.01);
    }
}

/// Before any damage, with a very stiff interface the compliance follows corrected beam
/// theory with the Williams correction Δ ≈ 0.67 h (isotropic arms): C = 2(a + Δ)³/(3E′I B).
#[test]
fn stiff_interface_compliance_matches_corrected_beam_theory() {
    let mut cfg = config("configs/pirondi.toml");
    cfg.cohesive.k0_n_per_mm3 = 1e6;
    cfg.cohesive.tau_mpa = 50.0; // no damage in the elastic check
    for a0 in [40.0, 60.0] {
        cfg.specimen.crack_length_mm = a0;
        cfg.loading = SteppingParams::new(0.01, 2);
        let model = cfg.build(Par::default()).unwrap();
        let curve = run(&model, &BilinearLaw::new(cfg.cohesive_params()).unwrap(), &cfg.loading).unwrap();
        let p = curve.points[2];
        let (h, b) = (cfg.specimen.arm_thickness_mm, cfg.specimen.width_mm);
        let e = cfg.arm_moduli().0;
        let cbt = 2.0 * (a0 + 0.67 * h).powi(3) / (3.0 * e * h.powi(3) / 12.0 * b);
        let c = p.opening_mm / p.load_n;
        println!(
            "a0 = {a0}: compliance {c:.4e} vs CBT {cbt:.4e} ({:+.2} %)",
            100.0 * (c / cbt - 1.0)
        );
        assert!((c / cbt - 1.0).abs() < 0.02, "a0 {a0}: {c} vs {cbt}");
    }
}

/// An orthotropic DCB (the `hartlen_dcb` laminate: h = 2.7 mm, E₁ 19.3 GPa, E₂ 6.11 GPa,
/// G₁₂ 2.29 GPa, plane stress) with a stiff interface follows corrected beam theory with
/// Williams' orthotropic crack-length correction:
///
/// ```text
/// C = 8 (a + Δ)³ / (E₁ B h³),  Δ = h √( E₁/(11 G₁₂) · (3 − 2 (Γ/(1+Γ))²) ),  Γ = 1.18 √(E₁E₂)/G₁₂
/// ```
/// (Δ = 2.95 mm = 1.09 h here, against 0.66 h of the same formula for an isotropic arm with
/// ν = 0.3), within 1 % for a/h from 11 to 22; the isotropic Δ is more than 3 % off, so the
/// test tells the two apart.
/// The arm has 9 particle rows (dy = h/8) so that the discretization error stays well
/// below the tolerance.
#[test]
fn orthotropic_dcb_compliance_matches_corrected_beam_theory_with_williams_correction() {
    let mut cfg = config("configs/hartlen_dcb09.toml");
    cfg.adherend = czm_fit::material::Orthotropic::new(19_300.0, 6110.0, 2288.0, 0.3)
        .unwrap()
        .into();
    cfg.cohesive.k0_n_per_mm3 = 1e6;
    cfg.cohesive.tau_mpa = 200.0; // no damage in the elastic check
    cfg.discretization.adherend = [0.675, 0.3375];
    cfg.discretization.crack_path_dx = Some(0.3375);
    cfg.discretization.cohesive = 0.05;
    let (h, b) = (cfg.specimen.arm_thickness_mm, cfg.specimen.width_mm);
    let delta = cfg.williams_delta();
    assert!((delta - 2.9533).abs() < 1e-3, "Δ {delta}");
    let isotropic_delta = czm_fit::reduction::williams_delta_orthotropic(h, 1.0, 1.0, 1.0 / 2.6);
    for a0 in [30.0, 40.0, 60.0] {
        cfg.specimen.crack_length_mm = a0;
        cfg.loading = SteppingParams::new(0.01, 2);
        let model = cfg.build(Par::default()).unwrap();
        let curve = run(&model, &BilinearLaw::new(cfg.cohesive_params()).unwrap(), &cfg.loading).unwrap();
        let p = curve.points[2];
        let c = p.opening_mm / p.load_n;
        let cbt = |d: f64| 8.0 * (a0 + d).powi(3) / (19_300.0 * b * h.powi(3));
        println!(
            "a0 = {a0} (a/h {:.1}): compliance {c:.5e} vs CBT with the orthotropic Δ {:.5e} ({:+.2} %), isotropic Δ {:+.2} %",
            a0 / h,
            cbt(delta),
            100.0 * (c / cbt(delta) - 1.0),
            100.0 * (c / cbt(isotropic_delta) - 1.0)
        );
        assert!((c / cbt(delta) - 1.0).abs() < 0.01, "a0 {a0}: {c} vs {}", cbt(delta));
        assert!(
            (c / cbt(isotropic_delta) - 1.0).abs() > 0.03,
            "a0 {a0}: the isotropic Δ fits too"
        );
    }
}

/// Snap-back: compliant blocks (E = 100 MPa, 5 mm each) store more elastic energy at the
/// peak than the softening interface can take; the top displacement must decrease after
/// the peak. Displacement control stops with a clear error; path following (opening
/// control) traces the branch down to complete failure.
#[test]
fn snap_back_is_traced_by_path_following_and_refused_by_displacement_control() {
    use czm_fit::material::Elastic;
    let block = Elastic { e: 100.0, nu: 0.3 };
    let stepping = SteppingParams::new(0.6, 300);
    let err = match czm_fit::verify::run_cohesive_patch_with(1, block, 5.0, &stepping, Par::default()) {
        Ok(r) => panic!(
            "displacement control passed a snap-back: max law error {:e}",
            r.max_rel_error
        ),
        Err(e) => e,
    };
    assert!(err.to_string().contains("did not converge"), "{err}");
    // the failure carries the converged part of the curve: up to the snap-back, not beyond
    let partial = err.partial_curve().expect("Newton failures carry the partial curve");
    assert!(partial.stats.steps > 10 && partial.points.len() == partial.stats.steps + 1);
    let last = partial.points.last().unwrap();
    assert!(last.load_n > 0.0 && last.opening_mm < 0.6, "{last:?}");
    let path = SteppingParams {
        path_following: true,
        ..stepping
    };
    let r = czm_fit::verify::run_cohesive_patch_with(1, block, 5.0, &path, Par::default()).unwrap();
    let peak = r
        .opening_mm
        .iter()
        .zip(&r.traction_mpa)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let min_after_peak = r
        .opening_mm
        .iter()
        .skip_while(|&&d| d < *peak.0)
        .cloned()
        .fold(f64::INFINITY, f64::min);
    println!(
        "snap-back: peak at opening {:.4}, opening falls to {:.4}",
        peak.0, min_after_peak
    );
    assert!(min_after_peak < 0.9 * peak.0, "no snap-back traced");
    println!(
        "snap-back run: {:?}, {} steps under separation control",
        r.stats, r.path_controlled_steps
    );
    // the controller's record of this run (deterministic, measured when the controller was
    // shared by both models, re-measured with the particle-AMD ordering of the sparse LU:
    // beyond the peak the localization is a bifurcation that round-off selects, so the step
    // and iteration counts follow the LU's pivot order): every one of the 120 traction points
    // failed at the end
    let s = r.stats;
    assert_eq!(
        (
            s.steps,
            s.newton_iterations,
            s.cutbacks,
            s.failed_points,
            r.path_controlled_steps
        ),
        (489, 24, 1, 120, 11),
        "{s:?}"
    );
    // Up to the peak the interface opens uniformly and follows the law exactly; beyond it the
    // softening interface may localize under the control of one point (a physical
    // bifurcation), so the mean separation no longer determines the traction there.
    let k_peak = r
        .traction_mpa
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0;
    let pre_peak = (0..=k_peak)
        .map(|k| (r.traction_mpa[k] - r.law_mpa[k]).abs() / 5.0)
        .fold(0.0, f64::max);
    assert!(pre_peak < 1e-6, "pre-peak law error {pre_peak:e}");
    assert!(r.traction_mpa.last().unwrap().abs() < 1e-6 * 5.0);
}

// ---------------------------------------------------------------------------------------
// Identification (§5.1, Eqs. 5.1–5.2)
// ---------------------------------------------------------------------------------------

use czm_fit::doe::{
    fit, sweep, with_noise, FitOptions, ForwardModel, ModeIForward, ParamVector, Region, RunCache, Scale, Target,
    TargetCurve, K0_I, TAU_I,
};

/// The paper specimen on a coarse (fast) discretization.
fn coarse_paper_config() -> czm_fit::specimen::DcbConfig {
    let mut cfg = config("configs/paper_mode1_a50.toml");
    cfg.discretization.adherend = [4.0, 2.0];
    cfg.discretization.crack_path_dx = Some(2.0);
    cfg.discretization.cohesive = 0.5;
    cfg.loading.steps = 100;
    cfg.loading.max_opening_mm = 3.05;
    cfg
}

/// [`coarse_paper_config`] as a forward model.
fn coarse_paper_model() -> ModeIForward {
    ModeIForward::ssph(&coarse_paper_config(), Par::default()).unwrap()
}

/// A noise-free "experiment" made by the same model at known parameters, resampled at 200
/// equally spaced openings.
fn synthetic(model: &ModeIForward, tau: f64, k0: f64) -> TargetCurve {
    let c = model.simulate(&ParamVector::tau_k0(tau, k0)).unwrap();
    let pts = (1..=200)
        .map(|i| 0.015 * i as f64)
        .map(|d| (d, c.load_at(d).unwrap()))
        .collect();
    TargetCurve::new(pts).unwrap()
}

/// One run cache shared by two models (the coarse SSPH model and the beam model of the same
/// config, and the SSPH model under another G_Ic) never answers one model with the other's
/// curve: the key holds each model's identity, not only the (τ_cr, K₀) bits.
#[test]
fn a_shared_run_cache_keeps_the_models_apart() {
    let ssph = coarse_paper_model();
    let mut cfg = config("configs/paper_mode1_a50.toml");
    cfg.loading = SteppingParams {
        max_opening_mm: 3.05,
        steps: 100,
        ..cfg.loading
    };
    let beam = ModeIForward::beam(&cfg).unwrap();
    // the specimen model of `coarse_paper_model`, another law
    let mut tougher = coarse_paper_config();
    tougher.cohesive.g_ic_n_per_mm *= 1.2;
    let tougher = ModeIForward::ssph(&tougher, Par::default()).unwrap();
    let cache = RunCache::default();
    let (tau, k0) = (11.6, 2940.0);
    let peak = |m: &dyn ForwardModel| {
        cache
            .curve(m, &ParamVector::tau_k0(tau, k0))
            .unwrap()
            .peak()
            .unwrap()
            .load_n
    };
    let (p_ssph, p_beam, p_tough) = (peak(&ssph), peak(&beam), peak(&tougher));
    assert_eq!(cache.forward_runs(), 3, "each model ran once");
    assert!((p_ssph - p_beam).abs() > 1e-3 * p_ssph, "beam {p_beam} = ssph {p_ssph}");
    assert!(p_tough > 1.02 * p_ssph, "G_Ic × 1.2 gave {p_tough} against {p_ssph}");
    // asked again, each model gets its own curve from the cache
    assert_eq!((peak(&beam), peak(&ssph), peak(&tougher)), (p_beam, p_ssph, p_tough));
    assert_eq!((cache.forward_runs(), cache.hits()), (3, 3));
}

/// Noise-free data from the same model at (12.3 MPa, 2600 N/mm³), inside the region and off
/// the design points: the fit recovers τ_cr within 1 % and K₀ within 5 %.
#[test]
fn identification_recovers_known_parameters_from_noise_free_data() {
    let model = coarse_paper_model();
    let (tau, k0) = (12.3, 2600.0);
    let exp = synthetic(&model, tau, k0);
    assert_eq!(exp.peak_n, exp.raw_peak_n, "no smoothing of a record without scatter");
    let opts = FitOptions::new(Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap());
    let cache = RunCache::default();
    let r = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &opts,
        &cache,
        &|| {},
    )
    .unwrap();
    println!(
        "recovered τ {:.4} (truth {tau}), K0 {:.1} (truth {k0}); Y {:.2e}; {} runs",
        r.refined.params.get(TAU_I).unwrap(),
        r.refined.params.get(K0_I).unwrap(),
        r.refined.y,
        r.forward_runs
    );
    assert!((r.refined.params.get(TAU_I).unwrap() / tau - 1.0).abs() < 0.01);
    assert!((r.refined.params.get(K0_I).unwrap() / k0 - 1.0).abs() < 0.05);
    assert!(r.refined.y <= r.surface_optimum.y);
    assert!(!r.extrapolated && !r.notes.iter().any(|n| n.contains("EXTRAPOLATION")));
    // the design ran as a rotatable CCD: 4 factorial, 4 axial, 1 centre point
    assert_eq!(r.design.iter().filter(|d| d.stage == 0).count(), 9);
}

/// When the design's runs fail, the error says how many and the most common reason (here
/// every run: an energy-balance tolerance no curve meets).
#[test]
fn a_design_whose_runs_fail_says_how_many_and_why() {
    let cfg = coarse_paper_config();
    let strict = ModeIForward::ssph(
        &czm_fit::specimen::DcbConfig {
            loading: SteppingParams {
                max_energy_error: 1e-6,
                ..cfg.loading
            },
            ..cfg.clone()
        },
        Par::default(),
    )
    .unwrap();
    let exp = synthetic(&coarse_paper_model(), 12.3, 2600.0);
    let opts = FitOptions::new(Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap());
    let e = fit(
        &[Target {
            model: &strict,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("9 of 9 runs of design 0 failed; most common (9 runs): the energy balance"),
        "{e}"
    );
}

/// A linearly coded K₀ range wide enough that the rotatable design's axial point falls below
/// zero (400–4500: 2450 − √2·2050 = −449 N/mm³): the point is pulled in to half the range's
/// lower end (and noted), not refused.
#[test]
fn an_axial_point_below_zero_is_pulled_in() {
    let model = coarse_paper_model();
    let exp = synthetic(&model, 12.3, 2600.0);
    let region = Region::new([8.0, 16.0], [400.0, 4500.0]).unwrap();
    let mut opts = FitOptions::new(region.with_scale(K0_I, Scale::Linear));
    opts.refine_iterations = 10;
    let r = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    assert!(
        r.notes[0].contains("design 0: 1 point(s) beyond a parameter ≤ 0 pulled in"),
        "{:?}",
        r.notes
    );
    let low = r
        .design
        .iter()
        .filter(|d| d.stage == 0)
        .map(|d| d.params.get(K0_I).unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!((low - 200.0).abs() < 1e-9, "lowest K₀ of design 0: {low}");
}

/// K₀ over 100–4500 (log-coded) with τ_cr 8–16: the design's low-K₀ corner points have
/// τ_cr² ≥ 2 G_Ic K₀ (v_f ≤ v₀, no bilinear law; G_Ic = 0.4663 N/mm). They are pulled in
/// along the ray from the centre to 90 % of the way to the boundary, so every design point
/// and the refined optimum are admissible laws, and the fit still recovers the truth.
#[test]
fn design_points_where_the_law_does_not_exist_are_pulled_in() {
    let model = coarse_paper_model();
    let (tau, k0) = (12.3, 2600.0);
    let exp = synthetic(&model, tau, k0);
    let opts = FitOptions::new(Region::new([8.0, 16.0], [100.0, 4500.0]).unwrap());
    let r = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    println!(
        "notes {:?}; τ {:.4}, K₀ {:.1}",
        r.notes,
        r.refined.params.get(TAU_I).unwrap(),
        r.refined.params.get(K0_I).unwrap()
    );
    let note = r
        .notes
        .iter()
        .find(|n| n.contains("where the law is not admissible pulled in"));
    assert!(
        note.is_some_and(|n| n.starts_with("design 0:") && n.contains("v_f")),
        "{:?}",
        r.notes
    );
    let g = 0.4663;
    let first = r.design.iter().filter(|d| d.stage == 0);
    for d in first.clone() {
        assert!(
            d.params.get(TAU_I).unwrap().powi(2) < 2.0 * g * d.params.get(K0_I).unwrap(),
            "{d:?}"
        );
    }
    // a pulled point sits at 90 % of the way to the boundary τ² = 2 G K₀ on its ray: its
    // K₀ exceeds the boundary's τ²/(2G) by a margin, not by a rounding
    let tightest = first
        .map(|d| 2.0 * g * d.params.get(K0_I).unwrap() / d.params.get(TAU_I).unwrap().powi(2))
        .fold(f64::INFINITY, f64::min);
    assert!(tightest > 1.05, "closest design point to v_f = v₀: ratio {tightest}");
    let o = &r.refined;
    assert!(o.params.get(TAU_I).unwrap().powi(2) < 2.0 * g * o.params.get(K0_I).unwrap());
    assert!(
        (o.params.get(TAU_I).unwrap() / tau - 1.0).abs() < 0.01,
        "τ {}",
        o.params.get(TAU_I).unwrap()
    );
    assert!(
        (o.params.get(K0_I).unwrap() / k0 - 1.0).abs() < 0.05,
        "K₀ {}",
        o.params.get(K0_I).unwrap()
    );
}

/// A model whose loading stops before the record's last opening (2.9 mm against 3.0 mm):
/// every run ends early, and the error says by how much and what to raise; the design runs
/// come back with the error, each with its reason.
#[test]
fn runs_that_end_before_the_record_say_by_how_much_and_what_to_raise() {
    let mut cfg = coarse_paper_config();
    cfg.loading.max_opening_mm = 2.9;
    let short = ModeIForward::ssph(&cfg, Par::default()).unwrap();
    let exp = synthetic(&coarse_paper_model(), 12.3, 2600.0);
    let opts = FitOptions::new(Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap());
    let e = fit(
        &[Target {
            model: &short,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains(
            "9 of 9 runs of design 0 failed; most common (9 runs): ended up to 0.1000 mm before the record's last \
             opening (3.0000 mm): raise loading.max_opening_mm or let the fit extend it"
        ),
        "{text}"
    );
    let czm_fit::doe::FitError::Design(failure) = e else {
        panic!("not a design failure: {e:?}");
    };
    assert_eq!(failure.design.len(), 9);
    assert!(failure.design.iter().all(|d| d
        .error
        .as_deref()
        .is_some_and(|m| m.contains("0.1000 mm before the record's last opening"))));
}

/// Ranges that exclude the truth: the sequential designs walk out of them, and the fit says
/// so loudly (flag and note) instead of returning the point silently.
#[test]
fn an_optimum_outside_the_given_ranges_is_reported_as_an_extrapolation() {
    let model = coarse_paper_model();
    let exp = synthetic(&model, 12.3, 2600.0);
    let mut opts = FitOptions::new(Region::new([8.0, 10.0], [1500.0, 4500.0]).unwrap());
    opts.refine_iterations = 20;
    let r = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    println!(
        "τ {:.3}, K₀ {:.1}; notes {:?}",
        r.refined.params.get(TAU_I).unwrap(),
        r.refined.params.get(K0_I).unwrap(),
        r.notes
    );
    assert!(
        r.refined.params.get(TAU_I).unwrap() > 10.0,
        "stayed inside: {}",
        r.refined.params.get(TAU_I).unwrap()
    );
    assert!(r.extrapolated);
    assert!(
        r.notes
            .iter()
            .any(|n| n.starts_with("EXTRAPOLATION") && n.contains("tau_i 8–10")),
        "{:?}",
        r.notes
    );
}

/// A λ sweep reuses the design's forward runs, and its intervals are those of the fit at
/// the λ nearest the default 0.5 (computed there, in the same way); bad λ is refused.
#[test]
fn sweep_reuses_the_design_runs_and_refuses_bad_lambda() {
    let model = coarse_paper_model();
    let exp = TargetCurve::new(with_noise(&synthetic(&model, 11.0, 3200.0).points, 0.01, 7)).unwrap();
    let mut opts = FitOptions::new(Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap());
    opts.refine_iterations = 5;
    let target = [Target {
        model: &model,
        exp: &exp,
    }];
    let cache = RunCache::default();
    let results = sweep(&target, &[0.0, 0.5, 1.0], &opts, &cache, &|| {}).unwrap();
    let design_points = results[0].design.len();
    assert!(
        cache.hits() >= design_points,
        "{} hits for {design_points} design points",
        cache.hits()
    );
    let alone = fit(&target, 0.5, &opts, &RunCache::default(), &|| {}).unwrap();
    let intervals = |r: &czm_fit::doe::FitResult| -> Vec<[Option<f64>; 2]> {
        let u = r.uncertainty.as_ref().expect("an uncertainty");
        u.parameters.values().map(|p| p.profile_95).collect()
    };
    assert_eq!(results[1].refined.params.values, alone.refined.params.values);
    for r in &results {
        assert_eq!(intervals(r), intervals(&alone), "λ = {}", r.lambda);
    }
    assert!(fit(
        &[Target {
            model: &model,
            exp: &exp
        }],
        1.5,
        &opts,
        &cache,
        &|| {}
    )
    .unwrap_err()
    .to_string()
    .contains("λ"));
}

/// Regression: crack-path particles as fine as the cohesive spacing (dx = dxc = 0.25). The
/// traction is then integrated at dx/4 so that every test function sees several traction
/// points; with one point per particle spacing the peak was 8.5 % low and 7 % of the energy
/// went missing.
#[test]
fn fine_crack_path_particles_keep_the_cohesive_integral_resolved() {
    let mut cfg = config("configs/paper_mode1_a50.toml");
    cfg.discretization.crack_path_dx = Some(0.25);
    cfg.discretization.cohesive = 0.25;
    cfg.loading = SteppingParams::new(1.0, 50);
    let model = cfg.build(Par::default()).unwrap();
    let curve = run(&model, &BilinearLaw::new(cfg.cohesive_params()).unwrap(), &cfg.loading).unwrap();
    let peak = curve.peak().unwrap().load_n;
    println!(
        "dx = dxc = 0.25: peak {peak:.2} N, energy {:.2e}",
        curve.energy_balance_error()
    );
    assert!((peak / 892.88 - 1.0).abs() < 0.02);
    assert!(curve.energy_balance_error() < 0.01);
}

/// The fit command refuses bad input with a message naming the problem and writes nothing.
#[test]
fn fit_command_refuses_bad_input_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("czm-fit-badfit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let good: String = std::iter::once("displacement_mm,load_N\n".to_string())
        .chain((1..=20).map(|i| format!("{},{}\n", 0.01 * i as f64, 10.0 * i as f64)))
        .collect();
    let cases = [
        (write("nan.csv", &good.replace("0.05,50", "0.05,nan")), vec![], "nan"),
        (
            write("missing.csv", "displacement_mm,force_N\n0.1,1\n"),
            vec![],
            "load_N",
        ),
        // a backward step is cleaned, not refused (tests/raw_records.rs); a bad cleaning
        // option is refused
        (write("toe.csv", &good), vec!["--toe", "sideways"], "toe"),
        (write("ok.csv", &good), vec!["--lambda", "1.5"], "λ"),
        (write("ok2.csv", &good), vec!["--tau-range", "5,5"], "tau range"),
        (
            write("ok3.csv", &good),
            vec![
                "--factor",
                "tau_i=8,16",
                "--factor",
                "k0_i=1000,4000",
                "--factor",
                "g_ic=0.4,0.5",
                "--max-runs",
                "10",
            ],
            "one design over 3 factors takes 15",
        ),
    ];
    for (file, extra, needle) in cases {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_czm-fit"))
            // never the user's run cache, and a cold one per test process
            .env(
                "CZM_FIT_CACHE",
                std::env::temp_dir().join(format!("czm-fit-test-runs-{}", std::process::id())),
            )
            .arg("--exp")
            .arg(&file)
            .args(&extra)
            .arg("--out")
            .arg(&out)
            .arg("-q")
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{file:?} {extra:?} succeeded");
        assert!(
            err.to_lowercase().contains(&needle.to_lowercase()),
            "{file:?} {extra:?}: {err}"
        );
        assert!(!out.exists(), "{file:?}: output written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The fast beam model: during steady propagation the load follows LEFM with the
/// compliance-based crack length (G = P²a_eff²/(B E′I), a_eff = (3E′IC/2)^⅓) within 2 % of
/// G_c, and its peak is within 3 % of the SSPH model's on the paper specimen.
#[test]
fn beam_model_follows_lefm_and_the_ssph_peak() {
    let cfg = config("configs/paper_mode1_a50.toml");
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let beam = cfg.build_beam().unwrap().run(&law, &cfg.loading).unwrap();
    let (h, b) = (cfg.specimen.arm_thickness_mm, cfg.specimen.width_mm);
    let e = cfg.arm_moduli().0;
    let i = b * h.powi(3) / 12.0;
    let mut checked = 0;
    for p in beam
        .points
        .iter()
        .filter(|p| p.crack_length_mm > cfg.specimen.crack_length_mm + 20.0)
    {
        let a_eff = (1.5 * e * i * p.opening_mm / p.load_n).cbrt();
        let g = p.load_n.powi(2) * a_eff.powi(2) / (b * e * i);
        assert!(
            (g / cfg.cohesive.g_ic_n_per_mm - 1.0).abs() < 0.02,
            "G {g} at opening {}",
            p.opening_mm
        );
        checked += 1;
    }
    assert!(checked > 50, "propagation steps checked: {checked}");
    assert!(beam.energy_balance_error() < 0.01);
    let ssph = run(&cfg.build(Par::default()).unwrap(), &law, &cfg.loading).unwrap();
    let (pb, ps) = (beam.peak().unwrap().load_n, ssph.peak().unwrap().load_n);
    println!(
        "beam peak {pb:.2} N, SSPH {ps:.2} N ({:+.2} %)",
        100.0 * (pb / ps - 1.0)
    );
    assert!((pb / ps - 1.0).abs() < 0.03);
}

/// Path following of the beam model (separation control of the tip, the step bounded by the
/// load step): on the laminate DCB with a trilinear law it reproduces the opening-controlled
/// curve where that one runs (τ₁ = 22 MPa: E_f between them below 2e-3, the size of the
/// linear interpolation between 0.05 mm steps on the propagation sawtooth), and it passes the
/// node-by-node snap-backs of a strong, brittle tip part (τ₁ = 66 MPa), where opening control
/// cuts the step to round-off and stalls at its budget (measured: 31 000 steps, 80 s, at
/// 2.9 mm), in about as many steps as opening control takes, with the energy balance closed.
#[test]
fn beam_path_following_passes_the_snap_backs_of_a_brittle_tip() {
    use czm_fit::specimen::LawFamily;
    let mut cfg = config("configs/hartlen_dcb01.toml");
    assert_eq!(cfg.cohesive.law, LawFamily::Trilinear);
    assert!(cfg.loading.path_following);
    (cfg.cohesive.g_ic_n_per_mm, cfg.cohesive.k0_n_per_mm3) = (0.38, 10_000.0);
    (cfg.cohesive.tau_bridge_mpa, cfg.cohesive.g_bridge_n_per_mm) = (Some(0.45), Some(0.5));
    // the linear bridging part, whatever the config carries
    cfg.cohesive.bridge_exponent = None;
    let beam = cfg.build_beam().unwrap();
    let run_with = |tau_tip: f64, path_following: bool| {
        let mut c = cfg.clone();
        c.cohesive.tau_mpa = tau_tip;
        c.loading.path_following = path_following;
        c.validate().unwrap();
        beam.run(c.law().unwrap().as_ref(), &c.loading).unwrap()
    };
    let (controlled, opening) = (run_with(22.0, true), run_with(22.0, false));
    let reference: Vec<(f64, f64)> = opening.points.iter().map(|p| (p.opening_mm, p.load_n)).collect();
    let e_f = relative_load_misfit(&reference, &controlled, 400).unwrap();
    println!(
        "tau_tip 22: E_f {e_f:.2e} between path following ({} steps) and opening control ({} steps)",
        controlled.stats.steps, opening.stats.steps
    );
    assert!(e_f < 2e-3, "E_f {e_f}");
    assert!(controlled.points.iter().any(|p| p.path_controlled));
    let brittle = run_with(66.0, true);
    println!(
        "tau_tip 66: {} steps, {} cuts, energy error {:.2e}",
        brittle.stats.steps,
        brittle.stats.cutbacks,
        brittle.energy_balance_error()
    );
    assert!(brittle.points.last().unwrap().opening_mm >= cfg.loading.max_opening_mm - 1e-9);
    assert!(
        brittle.stats.steps < 2 * cfg.loading.steps,
        "{} steps",
        brittle.stats.steps
    );
    assert!(brittle.energy_balance_error() < 0.005);
}

/// SSPH path following of a bridging law retries a step whose Newton fails controlling a
/// separation ahead of the crack tip (a point whose tip part has not failed), as the beam
/// model controls. The law fitted to DCB-01 on the beam model (τ₁ 35, G₁ 0.357, τ₂ 0.457,
/// G₂ 0.622) at that fit's arm modulus (E₁ 37 430 MPa) bridges 20–28 mm behind the tip. The
/// largest separation of all unfailed points (the first choice) is then the crack mouth's,
/// which closes while the tip part snaps back: with the config's arms and separation nodes
/// of 0.1 mm (1 mm on the crack path) the first choice alone failed at 5.13 mm, and on the
/// config's spacings it stalled at 10.86 mm until the step budget ran out (10–15 min). With
/// the retry the run goes to the end, closes the energy balance, and its peak is within 3 % of
/// the beam model's (the same bound as for the bilinear law on the paper specimen).
#[test]
fn ssph_path_following_of_a_bridging_law_retries_a_failed_step_controlling_the_tip() {
    let mut cfg = config("configs/hartlen_dcb01.toml");
    cfg.adherend = cfg.adherend.with_axial_modulus(37_430.4);
    (cfg.cohesive.tau_mpa, cfg.cohesive.g_ic_n_per_mm) = (35.0, 0.35722);
    (cfg.cohesive.tau_bridge_mpa, cfg.cohesive.g_bridge_n_per_mm) = (Some(0.45728), Some(0.62155));
    // the linear bridging part, whatever the config carries
    cfg.cohesive.bridge_exponent = None;
    cfg.discretization.crack_path_dx = Some(1.0);
    cfg.discretization.cohesive = 0.1;
    cfg.validate().unwrap();
    let law = cfg.law().unwrap();
    let ssph = run(&cfg.build(Par::default()).unwrap(), law.as_ref(), &cfg.loading).unwrap();
    let last = ssph.points.last().unwrap();
    println!(
        "SSPH: {} steps ({} path-controlled), {} cuts, to {:.2} mm, crack {:.1} mm, energy error {:.2e}",
        ssph.stats.steps,
        ssph.points.iter().filter(|p| p.path_controlled).count(),
        ssph.stats.cutbacks,
        last.opening_mm,
        last.crack_length_mm,
        ssph.energy_balance_error()
    );
    assert!(last.opening_mm >= cfg.loading.max_opening_mm - 1e-9);
    assert!(ssph.points.iter().any(|p| p.path_controlled));
    // the bridged zone holds the crack mouth at the end: the visible crack has grown by more
    // than the 20 mm bridge while the mouth's point carries traction
    assert!(last.crack_length_mm > cfg.specimen.crack_length_mm + 20.0);
    let beam = cfg.build_beam().unwrap().run(law.as_ref(), &cfg.loading).unwrap();
    let (pb, ps) = (beam.peak().unwrap().load_n, ssph.peak().unwrap().load_n);
    println!(
        "beam peak {pb:.2} N, SSPH {ps:.2} N ({:+.2} %)",
        100.0 * (pb / ps - 1.0)
    );
    assert!((pb / ps - 1.0).abs() < 0.03);
}

/// The trilinear (bridging) law makes an R-curve: on the laminate DCB (beam model, a₀ =
/// 41.25 mm, orthotropic arm) the energy release rate of the simulated curve, reduced as a
/// record would be with the compliance-based crack length (G = P² a_eff²/(B E′I),
/// a_eff = (3E′IC/2)^⅓), starts at G₁ plus the bridging work to the tip's failure opening when the crack grows and rises to G₁ + G₂
/// once the bridging zone is fully developed (the bridging part fails at the end of it).
/// The visible crack (tip part failed) runs ahead of the fully failed point.
#[test]
fn a_trilinear_law_makes_a_rising_r_curve_from_g1_to_g1_plus_g2() {
    use czm_fit::specimen::LawFamily;
    let mut cfg = config("configs/hartlen_dcb09.toml");
    let (g1, g2) = (0.35, 0.65);
    cfg.cohesive.law = LawFamily::Trilinear;
    (
        cfg.cohesive.tau_mpa,
        cfg.cohesive.g_ic_n_per_mm,
        cfg.cohesive.k0_n_per_mm3,
    ) = (20.0, g1, 10_000.0);
    (cfg.cohesive.tau_bridge_mpa, cfg.cohesive.g_bridge_n_per_mm) = (Some(2.0), Some(g2));
    // the linear bridging part, whatever the config carries
    cfg.cohesive.bridge_exponent = None;
    cfg.validate().unwrap();
    cfg.loading.max_opening_mm = 30.0;
    cfg.loading.steps = 600;
    let law = cfg.law().unwrap();
    let beam = cfg.build_beam().unwrap().run(law.as_ref(), &cfg.loading).unwrap();
    assert!(beam.energy_balance_error() < 0.01, "{}", beam.energy_balance_error());
    let (h, b) = (cfg.specimen.arm_thickness_mm, cfg.specimen.width_mm);
    let e = cfg.arm_moduli().0;
    let i = b * h.powi(3) / 12.0;
    let a0 = cfg.specimen.crack_length_mm;
    let g_of = |p: &czm_fit::solver::CurvePoint| {
        let a_eff = (1.5 * e * i * p.opening_mm / p.load_n).cbrt();
        p.load_n.powi(2) * a_eff.powi(2) / (b * e * i)
    };
    let growing: Vec<_> = beam.points.iter().filter(|p| p.crack_length_mm > a0).collect();
    assert!(growing.len() > 100, "{} growth steps", growing.len());
    let initiation = g_of(growing[0]);
    let last = growing[growing.len() - 1];
    let plateau = g_of(last);
    // at initiation the tip has dissipated G₁ and the bridging part the work to the tip's
    // failure opening v_f1: ½τ₂v₀ + τ₂/(v_f2 − v₀) [v_f2 (v_f1 − v₀) − (v_f1² − v₀²)/2]
    let (tau2, v0) = (2.0, (20.0 + 2.0) / 10_000.0);
    let (vf1, vf2) = (2.0 * g1 / 20.0, 2.0 * g2 / tau2);
    let bridged = 0.5 * tau2 * v0 + tau2 / (vf2 - v0) * (vf2 * (vf1 - v0) - 0.5 * (vf1 * vf1 - v0 * v0));
    println!(
        "R-curve: G {initiation:.4} N/mm at initiation (G₁ {g1} + bridging work {bridged:.4}), {plateau:.4} after {:.1} mm of growth (G₁ + G₂ {})",
        last.crack_length_mm - a0,
        g1 + g2
    );
    assert!(
        (initiation / (g1 + bridged) - 1.0).abs() < 0.05,
        "initiation {initiation}"
    );
    assert!((plateau / (g1 + g2) - 1.0).abs() < 0.05, "plateau {plateau}");
    // it rises: the G over the growth, in fifths, increases
    let fifths: Vec<f64> = (1..=5).map(|k| g_of(growing[k * (growing.len() - 1) / 5])).collect();
    assert!(fifths.windows(2).all(|w| w[1] >= w[0] - 0.01), "{fifths:?}");
}

/// Noise-free data from the beam model at known parameters: the fit with the beam model
/// recovers τ_cr within 1 % and K₀ within 5 %.
#[test]
fn identification_with_the_beam_model_recovers_known_parameters() {
    let mut cfg = config("configs/paper_mode1_a50.toml");
    cfg.loading.max_opening_mm = 3.05;
    cfg.loading.steps = 100;
    let model = ModeIForward::beam(&cfg).unwrap();
    let (tau, k0) = (10.7, 3400.0);
    let c = model.simulate(&ParamVector::tau_k0(tau, k0)).unwrap();
    let exp = TargetCurve::new(
        (1..=200)
            .map(|i| 0.015 * i as f64)
            .map(|d| (d, c.load_at(d).unwrap()))
            .collect(),
    )
    .unwrap();
    let opts = FitOptions::new(Region::new([8.0, 16.0], [1500.0, 4500.0]).unwrap());
    let r = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    println!(
        "beam fit: τ {:.4} (truth {tau}), K0 {:.1} (truth {k0})",
        r.refined.params.get(TAU_I).unwrap(),
        r.refined.params.get(K0_I).unwrap()
    );
    assert!((r.refined.params.get(TAU_I).unwrap() / tau - 1.0).abs() < 0.01);
    assert!((r.refined.params.get(K0_I).unwrap() / k0 - 1.0).abs() < 0.05);
}

/// §5.1 with the continuum adhesive layer (3 GPa, ν 0.3, 0.3 mm) and the same K₀: the
/// reference README says the peak moves by only +0.06 % from the zero-thickness one and the
/// compliance-based Δ grows from 11.86 to 12.21 mm, i.e. the initial slope drops by the
/// factor (61.86/62.21)³. Both within 1 %.
#[test]
fn continuum_adhesive_layer_matches_the_reference_shifts() {
    let cfg = config("configs/paper_mode1_a50_adhesive.toml");
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let model = cfg.build(Par::default()).unwrap();
    let curve = run(&model, &law, &cfg.loading).unwrap();
    let reference = reference("experiments/paper_mode1_a50_reference.csv");
    let peak_ref = reference.iter().map(|p| p.1).fold(0.0, f64::max) * 1.0006;
    let slope_ref = reference[1].1 / reference[1].0 * (61.86f64 / 62.21).powi(3);
    let peak = curve.peak().unwrap().load_n;
    let slope = curve.points[1].load_n / curve.points[1].opening_mm;
    println!("adhesive layer: peak {peak:.2} vs {peak_ref:.2}, slope {slope:.1} vs {slope_ref:.1}");
    assert!((peak / peak_ref - 1.0).abs() < 0.01);
    assert!((slope / slope_ref - 1.0).abs() < 0.01);
    assert!(curve.energy_balance_error() < 0.01);
}

/// Mixed mode (§6.2): R = −2, a₀ = 80, both arms, vise clamp over 25 mm, on the shipped
/// square particles; the top-arm peak within 0.15 % and E_f within 0.002 of the converged
/// reference (issue 13's targets for the two-arm cases; the reference's peak changed by less
/// than 0.01 % between its last two meshes, so the tolerance measures the forward model:
/// −0.11 %, E_f 0.0014, where the previous 2:1 particles gave +0.44 %), energy balance within
/// 1 %.
#[test]
fn mixed_mode_r_minus_2_matches_the_independent_reference() {
    let cfg = config("configs/mixed_R-2_a80.toml");
    let reference = reference("experiments/mixed_R-2_a80_reference.csv");
    let model = cfg.build(Par::default()).unwrap();
    let curve = run(&model, &BilinearLaw::new(cfg.cohesive_params()).unwrap(), &cfg.loading).unwrap();
    let p_ref = reference.iter().map(|p| p.1).fold(0.0, f64::max);
    let peak = curve.peak().unwrap().load_n;
    println!(
        "R = −2: peak {peak:.2} N vs {p_ref:.2} N ({:+.2} %), energy {:.2e}",
        100.0 * (peak / p_ref - 1.0),
        curve.energy_balance_error()
    );
    let e_f = relative_load_misfit(&reference, &curve, 100).unwrap();
    println!("R = −2: E_f {e_f:.4}");
    assert!((peak / p_ref - 1.0).abs() <= 1.5e-3);
    assert!(curve.energy_balance_error() < 0.01);
    assert!(e_f <= 2e-3);

    // Ψ of Eq. 3.4 (CBT of the simulated F₁, F₂, a) against the local mode mix: the mix of
    // the energy the cohesive zone releases per unit of crack growth. dΨ = ε sin 2Ψ / 4 for
    // a relative error ε in G_II/G_I, so 3° at Ψ ≈ 35° is CBT partitioning G_II/G_I within
    // about 20 %, what beam theory can promise for a clamped, cohesive DCB.
    let mixity = curve_mixity(&curve, &cfg.cbt_beam().unwrap(), None).unwrap();
    let windows = curve.growth_energies(cfg.specimen.width_mm, GROWTH_WINDOW_MM);
    assert!(windows.len() >= 10, "{} growth windows", windows.len());
    for w in &windows {
        let [s, e] = w.steps;
        let cbt = (s + 1..=e).map(|k| mixity.steps[k].psi_deg).sum::<f64>() / (e - s) as f64;
        let local = mixity_deg(w.g_i, w.g_ii);
        assert!(
            (cbt - local).abs() < 3.0,
            "a = {:.1}: Ψ_CBT {cbt:.2}° vs local {local:.2}°",
            w.crack_mm
        );
        assert!(cbt > 15.0 && cbt < 60.0, "Ψ {cbt}");
    }
}

/// Swapping the arms (R → 1/R drives the other arm with the same λ) mirrors the results
/// about the cohesive line: (δ₁, δ₂, F₁, F₂) → (δ₂, δ₁, F₂, F₁), same crack and energies.
/// R = +1 on the two-arm model (vise clamp) is pure mode I: F_II = (F₁ − F₂)/2 ≈ 0.
#[test]
fn swapping_the_arms_mirrors_the_results_and_r_plus_1_has_no_mode_ii_load() {
    let mut cfg = config("configs/mixed_R-2_a80.toml");
    cfg.loading.max_opening_mm = 1.6;
    cfg.loading.steps = 64;
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let curve_of = |ratio: f64| {
        let mut c = cfg.clone();
        c.specimen.ratio_r = ratio;
        run(&c.build(Par::default()).unwrap(), &law, &c.loading).unwrap()
    };
    let (a, b) = (curve_of(-2.0), curve_of(-0.5));
    assert_eq!(a.points.len(), b.points.len());
    assert!(a.points.last().unwrap().crack_length_mm > 85.0, "the crack must grow");
    let peak = a.peak().unwrap().load_n;
    for (p, q) in a.points.iter().zip(&b.points) {
        let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-6 * scale;
        assert!(close(p.delta1_mm, q.delta2_mm, 1.0) && close(p.delta2_mm, q.delta1_mm, 1.0));
        assert!(
            close(p.load_n, q.load2_n, peak) && close(p.load2_n, q.load_n, peak),
            "{p:?}\n{q:?}"
        );
        assert_eq!(p.crack_length_mm, q.crack_length_mm);
        assert!(close(
            p.dissipated_nmm,
            q.dissipated_nmm,
            a.points.last().unwrap().dissipated_nmm
        ));
    }
    let plus = curve_of(1.0);
    assert!(plus.points.last().unwrap().crack_length_mm > 85.0);
    for p in &plus.points[1..] {
        assert!(
            (p.load_n - p.load2_n).abs() <= 1e-6 * p.load_n.abs(),
            "F₁ {} F₂ {}",
            p.load_n,
            p.load2_n
        );
        assert!(p.dissipated_by_mode_nmm[1] <= 1e-9 * p.dissipated_nmm.max(1e-300));
    }
}

/// Pure mode II (R = −1, a₀ = 80): the peak (about 1520 N in the reference model, issue 6)
/// is followed by a snap-back that path following traces with δ₁ decreasing; F_I = (F₁+F₂)/2
/// vanishes to 1e-6 of F_II on the symmetric specimen.
#[test]
fn pure_mode_ii_snaps_back_under_path_following_with_zero_mode_i_load() {
    let cfg = config("configs/mode2_a80.toml");
    let model = cfg.build(Par::default()).unwrap();
    let curve = run(&model, &BilinearLaw::new(cfg.cohesive_params()).unwrap(), &cfg.loading).unwrap();
    let (k, peak) = curve
        .points
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.load_n.total_cmp(&b.1.load_n))
        .unwrap();
    println!("mode II: peak {:.1} N at δ₁ = {:.3} mm", peak.load_n, peak.delta1_mm);
    assert!((peak.load_n / 1520.0 - 1.0).abs() < 0.03);
    let min_after = curve.points[k..]
        .iter()
        .map(|p| p.delta1_mm)
        .fold(f64::INFINITY, f64::min);
    assert!(
        min_after < 0.95 * peak.delta1_mm,
        "no snap-back: δ₁ falls only to {min_after}"
    );
    assert!(curve.points[k..].iter().any(|p| p.path_controlled));
    assert!(
        curve.energy_balance_error() < 0.01,
        "energy {:e}",
        curve.energy_balance_error()
    );
    for p in &curve.points[1..] {
        let (f_i, f_ii) = (0.5 * (p.load_n + p.load2_n), 0.5 * (p.load_n - p.load2_n));
        assert!(f_i.abs() <= 1e-6 * f_ii.abs().max(1.0), "F_I {f_i} F_II {f_ii}");
    }
    // A.14 in pure mode II: every failed point dissipated exactly G_IIc, all of it in mode II
    let g_iic = cfg.cohesive_params().g_iic;
    let grown: Vec<_> = curve.points.iter().filter(|p| p.crack_length_mm > 80.0).collect();
    assert!(grown.len() > 50);
    for p in grown {
        let [d_i, d_ii] = p.tip_dissipated_n_per_mm;
        assert!(d_i.abs() < 1e-12 && (d_ii / g_iic - 1.0).abs() < 1e-9, "{d_i} {d_ii}");
        // D_I < 1e-12 (round-off of the F_I = 0 split) moves Ψ by √(D_I/D_II) < 1e-6 rad
        assert!(90.0 - tip_mixity_deg(p) < 1e-4, "{}", tip_mixity_deg(p));
    }
    // with Δ from the mode I run (config), the CBT mixity of the curve is 90° throughout
    let mixity = curve_mixity(&curve, &cfg.cbt_beam().unwrap(), cfg.specimen.crack_correction_mm).unwrap();
    assert!(mixity.steps[1..]
        .iter()
        .all(|s| s.psi_deg == 90.0 && s.g_i.abs() < 1e-6 * s.g_ii));
}

/// §5.2: τ_II from the nearly linear part of a noise-free mode II record made by the model
/// at τ_II = 40 MPa (the same discretization and steps, so only the E_f sampling and Brent's
/// tolerance stand between the fit and 40: 1e-3 relative). The record ends at its peak; a
/// smaller τ_II snaps back inside the range, which is what pins the value.
#[test]
fn mode_ii_fit_recovers_tau_ii_from_the_nearly_linear_part() {
    use czm_fit::doe::{fit_mode2, DcbMode2Forward, Mode2Forward, Mode2Options};
    let mut cfg = config("configs/mode2_a80.toml");
    cfg.loading.steps = 200;
    let model = DcbMode2Forward::from_config(&cfg, Par::default()).unwrap();
    let truth = model.full_curve(40.0).unwrap();
    let peak = truth.peak().unwrap();
    let record: Vec<(f64, f64)> = truth
        .points
        .iter()
        .skip(1)
        .take_while(|p| p.delta1_mm <= peak.delta1_mm)
        .map(|p| (p.delta1_mm, p.load_n))
        .collect();
    assert!(record.len() > 50);
    let opts = Mode2Options {
        grid: 6,
        ..Mode2Options::default()
    };
    let fit = fit_mode2(&model, &record, &opts).unwrap();
    println!("{:?} {:?} τ {}", fit.range, fit.interval_95_mpa, fit.tau_ii_mpa);
    assert_eq!(fit.range.ended_by, "peak");
    assert!((fit.tau_ii_mpa / 40.0 - 1.0).abs() < 1e-3, "{}", fit.tau_ii_mpa);
    let [lo, hi] = fit.interval_95_mpa;
    assert!(
        lo <= fit.tau_ii_mpa && fit.tau_ii_mpa <= hi && hi - lo < 0.5,
        "[{lo}, {hi}]"
    );
    assert_eq!(fit.interval_open, [false, false]);
    assert!(fit.e_f < 1e-3, "{}", fit.e_f);
    assert!(model.tau_ii_limit() > 64.0 && model.tau_ii_limit() < 65.0);
}

#[test]
fn the_two_arm_setup_is_the_same_serial_and_parallel() {
    // the condensation's blocked adjoint solves must not depend on the thread count
    let cfg = config("configs/mixed_R-2_a80.toml");
    let law = BilinearLaw::new(cfg.cohesive_params()).unwrap();
    let mut loading = cfg.loading;
    loading.max_opening_mm *= 0.2;
    loading.steps = 20;
    let serial = run(&cfg.build(Par::Seq).unwrap(), &law, &loading).unwrap();
    let parallel = run(&cfg.build(Par::default()).unwrap(), &law, &loading).unwrap();
    // bit for bit (CurvePoint's NaN fields make == useless)
    let bits = |c: &czm_fit::solver::Curve| -> Vec<[u64; 4]> {
        c.points
            .iter()
            .map(|p| [p.opening_mm, p.load_n, p.load2_n, p.dissipated_nmm].map(f64::to_bits))
            .collect()
    };
    assert_eq!(bits(&serial), bits(&parallel));
    assert!(serial.points.len() > 10);
}

/// Three factors (τ_cr, K₀ and G_Ic of the bilinear law, by name) fitted with the beam model
/// to its own noise-free curve at (10.7 MPa, 3400 N/mm³, 0.52 N/mm), off the design points:
/// the 15-run CCD (2³ core), the 10-term surface and the 3-D refinement recover τ_cr and
/// G_Ic within 1 % and K₀ within 5 % (the 2-factor test's tolerances: K₀ moves the curve
/// least).
#[test]
fn identification_over_three_factors_recovers_tau_k0_and_gc() {
    use czm_fit::doe::{Factor, FitResult};
    let mut cfg = config("configs/paper_mode1_a50.toml");
    cfg.loading.max_opening_mm = 3.05;
    cfg.loading.steps = 100;
    let model = ModeIForward::beam(&cfg).unwrap();
    let truth = ParamVector::new(&["tau_i".into(), "k0_i".into(), "g_ic".into()], &[10.7, 3400.0, 0.52]);
    let c = model.simulate(&truth).unwrap();
    let exp = TargetCurve::new(
        (1..=200)
            .map(|i| 0.015 * i as f64)
            .map(|d| (d, c.load_at(d).unwrap()))
            .collect(),
    )
    .unwrap();
    let region = Region::from_factors(vec![
        Factor::new("tau_i", [8.0, 16.0], Scale::Linear),
        Factor::new("k0_i", [1500.0, 4500.0], Scale::Log),
        Factor::new("g_ic", [0.4, 0.6], Scale::Linear),
    ])
    .unwrap();
    let opts = FitOptions::new(region);
    let r: FitResult = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &opts,
        &RunCache::default(),
        &|| {},
    )
    .unwrap();
    println!(
        "3 factors: {} (truth {}); Y {:.2e}; {} runs; notes {:?}",
        r.refined.params.describe(),
        truth.describe(),
        r.refined.y,
        r.forward_runs,
        r.notes
    );
    assert_eq!(r.factors, ["tau_i", "k0_i", "g_ic"]);
    assert_eq!(r.design.iter().filter(|d| d.stage == 0).count(), 15, "8 + 6 + 1");
    assert_eq!(r.stages[0].surface.beta.len(), 10);
    let got = |n: &str| r.refined.params.get(n).unwrap() / truth.get(n).unwrap() - 1.0;
    assert!(got("tau_i").abs() < 0.01, "τ {:+.4}", got("tau_i"));
    assert!(got("g_ic").abs() < 0.01, "G_Ic {:+.4}", got("g_ic"));
    assert!(got("k0_i").abs() < 0.05, "K₀ {:+.4}", got("k0_i"));
    // a factor the law does not have is refused before any run
    let bad = Region::from_factors(vec![
        Factor::new("tau_i", [8.0, 16.0], Scale::Linear),
        Factor::new("tau9", [1.0, 2.0], Scale::Linear),
    ])
    .unwrap();
    let e = fit(
        &[Target {
            model: &model,
            exp: &exp,
        }],
        0.5,
        &FitOptions::new(bad),
        &RunCache::default(),
        &|| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("'tau9'") && e.contains("k0_i, tau_i, g_ic"), "{e}");
}

/// The series configs of the Hartlen laminates (issue 15, item 5) are one model with three
/// a₀: a specimen of the series is predicted from any of them with its own a₀ (README). Each
/// is read by the configs' reader, the DCB-06 one under the name the issue gives it.
#[test]
fn the_hartlen_series_configs_differ_only_in_the_initial_crack() {
    use czm_fit::specimen::LawFamily;
    let series = [("01", 37.64), ("06", 41.53), ("09", 41.25)]
        .map(|(n, a0)| (config(&format!("configs/hartlen_dcb{n}.toml")), a0));
    let reference = &series[1].0;
    assert_eq!(reference.cohesive.law, LawFamily::Trilinear);
    assert!(
        reference.record.columns.is_some(),
        "the series configs read the records' columns"
    );
    for (cfg, a0) in &series {
        assert_eq!(cfg.specimen.crack_length_mm, *a0);
        let mut same = cfg.clone();
        same.specimen.crack_length_mm = reference.specimen.crack_length_mm;
        assert_eq!(&same, reference, "a₀ {a0}");
    }
}
