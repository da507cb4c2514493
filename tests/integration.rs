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
