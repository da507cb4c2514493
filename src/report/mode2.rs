//! Files of the mode II fit: `fit_mode2.json`, `curves.csv`, `objective.csv`, Fig. 11
//! analogue and the objective against τ_II.
use std::path::Path;

use super::FitChecks;
use super::{csv_field, write_file, ReportError};
use crate::doe::Mode2Fit;
use crate::plot::{Chart, Series, Style};
use crate::solver::Curve;

/// Writes the outputs of a mode II fit: `record` is the whole experiment (δ₁, F₁) as
/// cleaned, `checks` what `fit_mode2.json` says about the record and the fit's quality
/// ([`FitChecks`]), `fitted` the full curve at the fitted τ_II.
pub fn write_mode2_fit(
    dir: &Path,
    record: &[(f64, f64)],
    checks: &FitChecks,
    fit: &Mode2Fit,
    fitted: &Curve,
    inputs: &serde_json::Value,
) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "inputs": inputs,
        "record_cleaning": checks.record_cleaning,
        "plausibility": checks.plausibility,
        "fit_quality": checks.fit_quality,
        "warnings": checks.warnings,
        "result": fit,
    }))
    .map_err(|source| ReportError::Json {
        what: "mode II fit",
        source,
    })?;
    let mut curves = String::from("delta1_mm,load_exp_N,in_fit_range\n");
    for &(d, f) in record {
        curves.push_str(&format!("{d:e},{f:e},{}\n", u8::from(d <= fit.range.end_delta1_mm)));
    }
    let mut fitted_csv = String::from("delta1_mm,load1_N,crack_length_mm,path_controlled\n");
    for p in &fitted.points {
        fitted_csv.push_str(&format!(
            "{:e},{:e},{:e},{}\n",
            p.delta1_mm,
            p.load_n,
            p.crack_length_mm,
            u8::from(p.path_controlled)
        ));
    }
    let mut objective = String::from("tau_ii_mpa,e_f,error\n");
    for e in &fit.evaluations {
        objective.push_str(&format!(
            "{:e},{:e},{}\n",
            e.tau_ii_mpa,
            e.e_f,
            csv_field(e.error.as_deref().unwrap_or(""))
        ));
    }
    let f_max = record.iter().map(|p| p.1).fold(0.0, f64::max);
    let end = fit.range.end_delta1_mm;
    let fig11 = Chart::new(
        "Fig. 11 analogue: mode II (R = −1), top arm",
        "top-arm load-line displacement δ₁ [mm]",
        "load F₁ [N]",
    )
    .with(Series::new("experiment", record.to_vec(), Style::Markers))
    .with(Series::new(
        format!("fit: τ_II = {:.2} MPa (E_f {:.4})", fit.tau_ii_mpa, fit.e_f),
        fitted.points.iter().map(|p| (p.delta1_mm, p.load_n)).collect(),
        Style::Line,
    ))
    .with(Series::new(
        format!("end of the fit range ({})", fit.range.ended_by),
        vec![(end, 0.0), (end, 1.05 * f_max)],
        Style::Dashed,
    ));
    let mut scan: Vec<(f64, f64)> = fit
        .evaluations
        .iter()
        .filter(|e| e.e_f.is_finite())
        .map(|e| (e.tau_ii_mpa, e.e_f))
        .collect();
    scan.sort_by(|a, b| a.0.total_cmp(&b.0));
    let objective_chart = Chart::new(
        "E_f (Eq. 5.2) over the nearly linear part against τ_II",
        "τ_II [MPa]",
        "E_f",
    )
    .with(Series::new("grid scan and Brent evaluations", scan, Style::LineMarkers))
    .with(Series::new("fit", vec![(fit.tau_ii_mpa, fit.e_f)], Style::Markers))
    .with(Series::new(
        format!(
            "95 % interval [{:.2}, {:.2}] MPa",
            fit.interval_95_mpa[0], fit.interval_95_mpa[1]
        ),
        fit.interval_95_mpa.iter().map(|&t| (t, fit.e_f)).collect(),
        Style::LineMarkers,
    ));
    write_file(dir, "fit_mode2.json", &json)?;
    write_file(dir, "curves.csv", &curves)?;
    write_file(dir, "fitted_curve.csv", &fitted_csv)?;
    write_file(dir, "objective.csv", &objective)?;
    fig11.save(&dir.join("fig11.png"), (900, 600))?;
    objective_chart.save(&dir.join("objective.png"), (900, 600))?;
    Ok(())
}
