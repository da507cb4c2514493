//! Whole-solver verification: patch tests and bimaterial jump function.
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
            let x = [
                x0 + (x1 - x0) * i as f64 / 40.0,
                y0 + (y1 - y0) * j as f64 / 10.0,
            ];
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
