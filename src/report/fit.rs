//! Files of the identification: `fit.json`, `design.csv`, `curves.csv`, figures, Tables 3–4.
use std::path::Path;

use super::{csv_field, write_file, ReportError};
use serde::Serialize;

use crate::doe::{symbol_and_unit, DesignPoint, FitQuality, FitResult, TargetCurve};
use crate::plot::{Chart, Heatmap, Series, Style};
use crate::reduction::CleaningReceipt;
use crate::solver::Curve;
use crate::workflow::{
    DiscretizationCheck, DistributionFit, DistributionsRun, FitRun, FittedLaw, Mode2Run, PartialFit, RecordCheck,
    RecordRun, SweepRun,
};
/// What a fit's JSON says about its record and its quality beside the result: the
/// cleaning's receipt (`record_cleaning`), the plausibility check (`plausibility`), the
/// fitted curve against the record's noise (`fit_quality`) and the warnings (`warnings`).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FitChecks<'a> {
    /// What the cleaning removed and changed.
    pub record_cleaning: &'a CleaningReceipt,
    /// The record against the specimen.
    pub plausibility: &'a RecordCheck,
    /// The fit against the record's noise.
    pub fit_quality: &'a FitQuality,
    /// The warnings, in words (also printed).
    pub warnings: &'a [String],
    /// The a-posteriori discretization check at the optimum (mode I fits).
    pub discretization_check: Option<&'a DiscretizationCheck>,
    /// The other records of a joint fit (`joint_records` of `fit.json`, with their E_f and
    /// E_p; empty for one record).
    #[serde(skip)]
    pub joint: &'a [RecordRun],
    /// The whole law at the optimum (`fitted_law` of `fit.json`; mode I fits).
    #[serde(skip)]
    pub fitted_law: Option<&'a FittedLaw>,
}

impl<'a> FitChecks<'a> {
    /// The checks of one mode I fit.
    pub fn of_fit(run: &'a FitRun) -> Self {
        Self {
            record_cleaning: &run.record_cleaning,
            plausibility: &run.plausibility,
            fit_quality: &run.fit_quality,
            warnings: &run.warnings,
            discretization_check: Some(&run.discretization_check),
            joint: &run.joint,
            fitted_law: Some(&run.fitted_law),
        }
    }

    /// The checks of the `k`-th fit of a sweep.
    pub fn of_sweep(run: &'a SweepRun, k: usize) -> Self {
        Self {
            record_cleaning: &run.record_cleaning,
            plausibility: &run.plausibility,
            fit_quality: &run.fit_quality[k],
            warnings: &run.warnings[k],
            discretization_check: Some(&run.discretization_checks[k]),
            joint: &[],
            fitted_law: None,
        }
    }

    /// The checks of a mode II fit (no discretization check).
    pub fn of_mode2(run: &'a Mode2Run) -> Self {
        Self {
            record_cleaning: &run.record_cleaning,
            plausibility: &run.plausibility,
            fit_quality: &run.fit_quality,
            warnings: &run.warnings,
            discretization_check: None,
            joint: &[],
            fitted_law: None,
        }
    }
}

/// A load–opening chart with the experiment as markers, named `exp_label`.
fn experiment_chart(title: &str, exp: &TargetCurve, exp_label: &str) -> Chart {
    Chart::new(title, "load-line opening δ₁ + δ₂ [mm]", "load F [N]").with(Series::new(
        exp_label,
        exp.points.clone(),
        Style::Markers,
    ))
}

/// The (opening, load) points of `curve` within the experiment's range.
fn within(curve: &Curve, exp: &TargetCurve) -> Vec<(f64, f64)> {
    curve
        .points
        .iter()
        .filter(|p| p.opening_mm <= exp.range()[1])
        .map(|p| (p.opening_mm, p.load_n))
        .collect()
}

/// The profile intervals' ends of the first two parameters of `r`, each on its axis through
/// the likelihood's centre (the others at the centre's values).
fn interval_ends(r: &FitResult) -> Vec<(f64, f64)> {
    let Some(u) = &r.uncertainty else {
        return Vec::new();
    };
    let names = &u.basis.parameters;
    if names.len() < 2 {
        return Vec::new();
    }
    let c = (u.basis.centre[&names[0]], u.basis.centre[&names[1]]);
    let mut pts = Vec::new();
    for end in interval(r, &names[0]).into_iter().flatten() {
        pts.push((end, c.1));
    }
    for end in interval(r, &names[1]).into_iter().flatten() {
        pts.push((c.0, end));
    }
    pts
}

/// The contour S − S_min = χ²₁(0.95) of the linearized likelihood over the first two
/// parameters (an ellipse in their logarithms, the others profiled out by the covariance's
/// 2×2 block: its shadow on each axis is the profile interval of a linear model; module doc
/// of `doe::uncertainty`), clamped to the plot's ranges `xr`, `yr`.
fn confidence_region(r: &FitResult, xr: [f64; 2], yr: [f64; 2]) -> Option<Vec<(f64, f64)>> {
    let b = &r.uncertainty.as_ref()?.basis;
    if b.parameters.len() < 2 {
        return None;
    }
    let cov = nalgebra::Matrix2::new(
        b.covariance_log[0][0],
        b.covariance_log[0][1],
        b.covariance_log[1][0],
        b.covariance_log[1][1],
    );
    let l = cov.cholesky()?.l();
    let radius = crate::doe::CHI2_1_95.sqrt();
    let centre = (b.centre[&b.parameters[0]], b.centre[&b.parameters[1]]);
    // clamped to the frame: a region larger than the plot runs along its border
    let pts: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = (k as f64).to_radians();
            let d = l * nalgebra::Vector2::new(a.cos(), a.sin()) * radius;
            (
                (centre.0 * d[0].exp()).clamp(xr[0], xr[1]),
                (centre.1 * d[1].exp()).clamp(yr[0], yr[1]),
            )
        })
        .collect();
    Some(pts)
}

/// The legend of the linearized region: a closed ellipse, which says so when the profiles
/// leave some of the first two parameters' sides unbounded by the data.
fn region_label(r: &FitResult) -> String {
    let open = (r.uncertainty.as_ref())
        .map(|u| u.basis.parameters.iter().take(2))
        .into_iter()
        .flatten()
        .flat_map(|name| interval(r, name))
        .filter(Option::is_none)
        .count();
    match open {
        0 => "95 % likelihood region (linearized)".into(),
        n => format!("95 % likelihood region (linearized; the profiles leave {n} of its sides unbounded)"),
    }
}

/// The 95 % profile interval of parameter `name` of `r`: its two ends (None for an unbounded
/// side, or without an uncertainty).
fn interval(r: &FitResult, name: &str) -> [Option<f64>; 2] {
    r.uncertainty
        .as_ref()
        .and_then(|u| u.parameters.get(name))
        .map_or([None, None], |p| p.profile_95)
}

/// An interval in words for a table: "[lo, hi]", "≥ lo", "≤ hi" or "unbounded" (4
/// significant figures).
fn interval_text(b: [Option<f64>; 2]) -> String {
    let g = |x: f64| {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    };
    match b {
        [Some(a), Some(b)] => format!("[{}, {}]", g(a), g(b)),
        [Some(a), None] => format!("≥ {}", g(a)),
        [None, Some(b)] => format!("≤ {}", g(b)),
        [None, None] => "unbounded".into(),
    }
}

/// The console lines of a fit's uncertainty: one per parameter (estimate ± standard error,
/// the verdict), then the correlation, each record's noise and the priors.
pub fn uncertainty_lines(r: &FitResult) -> Vec<String> {
    let Some(u) = &r.uncertainty else {
        return Vec::new();
    };
    let b = &u.basis;
    let mut lines: Vec<String> = (b.parameters.iter())
        .filter_map(|name| u.parameters.get(name).map(|p| (name, p)))
        .map(|(name, p)| {
            format!(
                "{name} = {:.5} ± {:.3} (standard error): {}",
                p.estimate, p.std_error, p.verdict
            )
        })
        .collect();
    for i in 0..b.parameters.len() {
        for j in i + 1..b.parameters.len() {
            lines.push(format!(
                "correlation of ln {} and ln {}: {:.3}",
                b.parameters[i], b.parameters[j], b.correlation[i][j]
            ));
        }
    }
    for (m, n) in b.records.iter().enumerate() {
        let record = if b.records.len() > 1 {
            format!("record {}: ", m + 1)
        } else {
            String::new()
        };
        lines.push(format!(
            "{record}noise σ = {:.3} N RMS over {} samples (variance function: {:.3} N absolute, {:.2} % of the load relative), lag-1 autocorrelation {:.2} (effective samples {:.0}){}",
            n.sigma_n,
            n.samples,
            n.noise_absolute_n,
            100.0 * n.noise_relative,
            n.lag1_autocorrelation,
            n.effective_samples,
            n.discretization_rms_n.map_or(String::new(), |d| format!(
                ", discretization error {d:.3} N RMS (Richardson)"
            ))
        ));
    }
    for (name, (median, s)) in &b.priors {
        lines.push(format!("prior: ln {name} ~ N(ln {median}, {s}²)"));
    }
    lines.push(format!(
        "{} profile runs, {} linearization(s) at the likelihood's centre",
        b.profile_runs, b.centre_linearizations
    ));
    if b.profiles_from_estimate {
        lines.push(
            "the likelihood's linearized centre lies outside the search box or where the law does not exist \
             (a direction the records barely bound): the profiles start from the estimate, and their bounds err wide"
                .to_string(),
        );
    }
    lines
}

/// `curves.csv`: the record's samples and the fitted curve's load at each.
fn curves_csv(exp: &TargetCurve, fitted: &Curve) -> String {
    let mut curves = String::from("displacement_mm,load_exp_N,load_fit_N\n");
    for &(d, f) in &exp.points {
        curves.push_str(&format!("{d:e},{f:e},{:e}\n", fitted.load_at(d).unwrap_or(f64::NAN)));
    }
    curves
}

/// `joint_records` of `fit.json`: the other records of a joint fit, each with its E_f and
/// E_p at the joint optimum (`result.refined.per_record`, whose first entry is the first
/// record's) and its checks.
fn joint_records(joint: &[RecordRun], result: &FitResult) -> Vec<serde_json::Value> {
    (joint.iter().enumerate())
        .map(|(k, rr)| {
            let parts = result.refined.per_record.get(k + 1);
            serde_json::json!({
                "record": rr.exp_label,
                "e_f": parts.map(|p| p.e_f),
                "e_p": parts.map(|p| p.e_p),
                "record_cleaning": rr.record_cleaning,
                "plausibility": rr.plausibility,
                "fit_quality": rr.fit_quality,
                "warnings": rr.warnings,
                "discretization_check": rr.discretization_check,
                "calibration": rr.calibration,
            })
        })
        .collect()
}

/// `design.csv`: every design point with its objective values, or the forward run's error;
/// columns `stage,x1…xk,<factor names>,e_f,e_p,y,error` (for the paper's fit
/// `stage,x1,x2,tau_i,k0_i,…`).
fn design_csv(design: &[DesignPoint]) -> String {
    let names = design.first().map_or(&[][..], |d| &d.params.names[..]);
    let coded: Vec<String> = (1..=names.len()).map(|i| format!("x{i}")).collect();
    let mut csv = format!("stage,{},{},e_f,e_p,y,error\n", coded.join(","), names.join(","));
    for d in design {
        csv.push_str(&format!(
            "{},{},{},{:e},{:e},{:e},{}\n",
            d.stage,
            joined(&d.coded),
            joined(&d.params.values),
            d.e_f,
            d.e_p,
            d.y,
            csv_field(d.error.as_deref().unwrap_or(""))
        ));
    }
    csv
}

/// Values for a markdown row: 4 significant digits each, ` | ` between.
fn md_values(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(" | ")
}

/// Values joined by commas, each printed in full.
fn joined(values: &[f64]) -> String {
    values.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

/// Writes what a fit that stopped at its design left (`fit.json` with `inputs`,
/// `record_cleaning` and `failure`: the notes, every design point with its error, and the
/// reason; `design.csv`), so that no failed run's reason is lost.
pub fn write_failed_fit(dir: &Path, partial: &PartialFit) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "inputs": partial.inputs,
        "record_cleaning": partial.record_cleaning,
        "failure": partial.failure,
    }))
    .map_err(|source| ReportError::Json { what: "fit", source })?;
    write_file(dir, "fit.json", &json)?;
    write_file(dir, "design.csv", &design_csv(&partial.failure.design))?;
    Ok(())
}

/// Writes the outputs of one fit; `exp_label` names the experiment in the figure
/// ([`crate::io::record_label`]), `checks` what `fit.json` says about the record and the
/// fit's quality ([`FitChecks`]), `fitted` is the curve at the refined optimum.
pub fn write_fit(
    dir: &Path,
    exp: &TargetCurve,
    exp_label: &str,
    checks: &FitChecks,
    result: &FitResult,
    fitted: &Curve,
    inputs: &serde_json::Value,
) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "inputs": inputs,
        "record_cleaning": checks.record_cleaning,
        "plausibility": checks.plausibility,
        "fit_quality": checks.fit_quality,
        "warnings": checks.warnings,
        "discretization_check": checks.discretization_check,
        "joint_records": joint_records(checks.joint, result),
        "fitted_law": checks.fitted_law,
        "result": result,
    }))
    .map_err(|source| ReportError::Json { what: "fit", source })?;
    let design = design_csv(&result.design);
    let curves = curves_csv(exp, fitted);
    let label = format!("fit: {} (λ = {})", result.refined.params.describe(), result.lambda);
    let mut chart = experiment_chart("Figs. 8–9 analogue: experiment and fitted curve", exp, exp_label)
        .with(Series::new(label, within(fitted, exp), Style::Line));
    for (k, rr) in checks.joint.iter().enumerate() {
        chart = chart
            .with(Series::new(rr.exp_label.clone(), rr.exp.points.clone(), Style::Markers))
            .with(Series::new(
                format!("joint fit on {}", rr.exp_label),
                within(&rr.fitted, &rr.exp),
                Style::Line,
            ));
        write_file(
            dir,
            &format!("record{}_curves.csv", k + 2),
            &curves_csv(&rr.exp, &rr.fitted),
        )?;
    }
    write_file(dir, "fit.json", &json)?;
    write_file(dir, "design.csv", &design)?;
    write_file(dir, "curves.csv", &curves)?;
    chart.save(&dir.join("fit_curve.png"), (900, 600))?;
    // the surface over the first two factors; with more, a slice through the refined
    // optimum (the other coded coordinates at the optimum's); a fit of one factor has none
    let Some(last) = result.stages.last() else {
        return Ok(());
    };
    let (r, s) = (&last.region, &last.surface);
    let alpha = result
        .design
        .iter()
        .filter(|d| d.stage + 1 == result.stages.len())
        .map(|d| d.coded[0].abs().max(d.coded[1].abs()))
        .fold(1.0, f64::max);
    let through = r.coded(&result.refined.params.values);
    let at = |x0: f64, x1: f64| -> Vec<f64> {
        let mut x = through.clone();
        (x[0], x[1]) = (x0, x1);
        x
    };
    // the last design's extent, widened to hold both optima (a refined optimum outside it,
    // an extrapolation, was drawn clamped to the edge) and the profile intervals' ends
    let first_two = |p: &[f64]| (p[0], p[1]);
    let ends = interval_ends(result);
    let shown: Vec<[f64; 2]> = [&result.surface_optimum.params.values, &result.refined.params.values]
        .into_iter()
        .map(|p| [p[0], p[1]])
        .chain(ends.iter().map(|&(x, y)| [x, y]))
        .collect();
    let holding = |range: [f64; 2], j: usize| {
        shown.iter().fold(range, |[lo, hi], p| {
            let pad = 0.05 * (hi - lo);
            [lo.min(p[j] - pad), hi.max(p[j] + pad)]
        })
    };
    // and 4 % of room, so that the axial points' markers are not cut by the frame
    let room = |[lo, hi]: [f64; 2]| [lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo)];
    let (xr, yr) = (
        room(holding(
            [r.natural(&at(-alpha, 0.0))[0], r.natural(&at(alpha, 0.0))[0]],
            0,
        )),
        room(holding(
            [r.natural(&at(0.0, -alpha))[1], r.natural(&at(0.0, alpha))[1]],
            1,
        )),
    );
    let field = |a: f64, b: f64| {
        let mut p = result.refined.params.values.clone();
        (p[0], p[1]) = (a, b);
        s.value(&r.coded(&p))
    };
    let (what, points) = match r.dim() {
        2 => ("response surface of Y", "design points"),
        _ => ("Y at the optimum's other factors", "design points (projected)"),
    };
    let last_design = || result.design.iter().filter(|d| d.stage + 1 == result.stages.len());
    let with_values = last_design().filter(|d| d.y.is_finite()).count();
    // a quadratic through as many points as it has terms fits them exactly: R² says nothing
    let r2 = if with_values > s.beta.len() {
        format!("R² = {:.4}", s.r2)
    } else {
        format!(
            "{with_values} runs with values for {} terms: exact, no R²",
            s.beta.len()
        )
    };
    let axis = |name: &str| match symbol_and_unit(name) {
        (symbol, "") => symbol.to_string(),
        (symbol, unit) => format!("{symbol} [{unit}]"),
    };
    let heat = Heatmap {
        title: format!("Fig. 10 analogue: {what} (λ = {}, {r2})", result.lambda),
        x_label: axis(&result.factors[0]),
        y_label: axis(&result.factors[1]),
        x_range: xr,
        y_range: yr,
        field: &field,
        markers: vec![
            (
                points.into(),
                last_design()
                    .filter(|d| d.y.is_finite())
                    .map(|d| first_two(&d.params.values))
                    .collect(),
            ),
            (
                "failed runs (no value)".into(),
                last_design()
                    .filter(|d| !d.y.is_finite())
                    .map(|d| first_two(&d.params.values))
                    .collect(),
            ),
            (
                "surface optimum".into(),
                vec![first_two(&result.surface_optimum.params.values)],
            ),
            ("refined optimum".into(), vec![first_two(&result.refined.params.values)]),
            ("95 % profile interval ends".into(), ends),
        ],
        contours: confidence_region(result, xr, yr)
            .map(|pts| (region_label(result), pts))
            .into_iter()
            .collect(),
        // a factor coded in its logarithm on a log axis, where its design is symmetric
        x_log: r.factors[0].scale == crate::doe::Scale::Log,
        y_log: r.factors[1].scale == crate::doe::Scale::Log,
    };
    heat.save(&dir.join("surface.png"), (900, 700))?;
    Ok(())
}

/// Writes `table3.csv`, `table3.md` and `fig9.png` (experiment, named `exp_label`, and the
/// fitted curve per λ); returns the markdown table. The intervals are the 95 % profile
/// intervals of the record's likelihood (the same for every λ; `doe::sweep`).
pub fn write_sweep(
    dir: &Path,
    exp: &TargetCurve,
    exp_label: &str,
    results: &[FitResult],
    curves: &[Curve],
) -> Result<String, ReportError> {
    let names = results.first().map_or(Vec::new(), |r| r.factors.clone());
    let bounds: Vec<String> = names.iter().map(|n| format!("{n}_lo,{n}_hi")).collect();
    let mut csv = format!("lambda,{},e_f,e_p,y,{}\n", names.join(","), bounds.join(","));
    let mut md = format!(
        "| λ | {} | E_f | E_p | Y | {} |\n|---|{}---|---|---|{}\n",
        names.join(" | "),
        names
            .iter()
            .map(|n| format!("{n} 95 %"))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(names.len()),
        "---|".repeat(names.len())
    );
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for r in results {
        let o = &r.refined;
        let intervals: Vec<[Option<f64>; 2]> = names.iter().map(|n| interval(r, n)).collect();
        csv.push_str(&format!(
            "{},{},{:e},{:e},{:e},{}\n",
            r.lambda,
            joined(&o.params.values),
            o.e_f,
            o.e_p,
            o.y,
            intervals
                .iter()
                .map(|b| format!("{},{}", cell(b[0]), cell(b[1])))
                .collect::<Vec<_>>()
                .join(",")
        ));
        md.push_str(&format!(
            "| {} | {} | {:.4} | {:.4} | {:.4} | {} |\n",
            r.lambda,
            md_values(&o.params.values),
            o.e_f,
            o.e_p,
            o.y,
            intervals
                .iter()
                .map(|b| interval_text(*b))
                .collect::<Vec<_>>()
                .join(" | ")
        ));
    }
    let mut chart = experiment_chart("Fig. 9 analogue: experiment and fits per λ", exp, exp_label);
    for (r, c) in results.iter().zip(curves) {
        chart = chart.with(Series::new(
            format!("λ = {}: {}", r.lambda, r.refined.params.describe()),
            within(c, exp),
            Style::Line,
        ));
    }
    write_file(dir, "table3.csv", &csv)?;
    write_file(dir, "table3.md", &md)?;
    chart.save(&dir.join("fig9.png"), (900, 600))?;
    Ok(md)
}

/// Writes `table4.csv` and `table4.md` (τ_cr, K₀, E_f, E_p per distribution) and
/// `table4.json` (the inputs, the record's `record_cleaning` and every fit); returns the
/// markdown table.
pub fn write_table4(dir: &Path, run: &DistributionsRun) -> Result<String, ReportError> {
    let rows = &run.fits;
    let names = rows.first().map_or(Vec::new(), |r| r.result.factors.clone());
    let mut csv = format!(
        "distribution,adherend_dx_mm,adherend_dy_mm,cohesive_dxc_mm,{},e_f,e_p,y,forward_runs,seconds\n",
        names.join(",")
    );
    let mut md = format!(
        "| distribution | adherend (dx, dy) | dxc | {} | E_f | E_p | seconds |\n|---|---|---|{}---|---|---|\n",
        names.join(" | "),
        "---|".repeat(names.len())
    );
    for DistributionFit {
        number: k,
        adherend: a,
        cohesive: dxc,
        result: r,
    } in rows
    {
        let o = &r.refined;
        csv.push_str(&format!(
            "{k},{},{},{dxc},{},{:e},{:e},{:e},{},{:.2}\n",
            a[0],
            a[1],
            joined(&o.params.values),
            o.e_f,
            o.e_p,
            o.y,
            r.forward_runs,
            r.seconds
        ));
        md.push_str(&format!(
            "| {k} | {}, {} | {dxc} | {} | {:.4} | {:.4} | {:.1} |\n",
            a[0],
            a[1],
            md_values(&o.params.values),
            o.e_f,
            o.e_p,
            r.seconds
        ));
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "inputs": run.inputs,
        "record_cleaning": run.record_cleaning,
        "fits": rows,
    }))
    .map_err(|source| ReportError::Json { what: "table4", source })?;
    write_file(dir, "table4.json", &json)?;
    write_file(dir, "table4.csv", &csv)?;
    write_file(dir, "table4.md", &md)?;
    Ok(md)
}
