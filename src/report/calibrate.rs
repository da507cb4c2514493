//! Files of a specimen calibration: `calibration.json`, `calibrated.toml` (the config with
//! the calibrated value, ready for `--config`), `calibration.png` (the initial line and the
//! model's) and `record.png` (the record as read, what the cleaning removed marked).
use std::path::Path;

use super::{write_file, ReportError};
use crate::analysis::CalibrationTarget;
use crate::plot::{Chart, Series, Style};
use crate::workflow::CalibrationRun;

/// The line δ = δ₀ + C F from F = 0 to `f_max`.
fn compliance_line(intercept: f64, compliance: f64, f_max: f64) -> Vec<(f64, f64)> {
    vec![(intercept, 0.0), (intercept + compliance * f_max, f_max)]
}

/// Writes the outputs of a calibration into `dir`.
pub fn write_calibration(dir: &Path, run: &CalibrationRun) -> Result<(), ReportError> {
    let c = &run.calibration;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "inputs": run.inputs,
        "record_cleaning": run.record_cleaning,
        "plausibility": run.plausibility,
        "initial_line": run.line,
        "calibration": c,
        "cbt_check": run.cbt.as_ref().ok(),
        "cbt_check_skipped": run.cbt.as_ref().err(),
        "warnings": run.warnings,
    }))
    .map_err(|source| ReportError::Json {
        what: "calibration",
        source,
    })?;
    let toml = toml::to_string(&run.config).map_err(|e| ReportError::Io {
        path: dir.join("calibrated.toml"),
        source: std::io::Error::other(e.to_string()),
    })?;
    let header = format!(
        "# {} = {} {} calibrated by `czm-fit calibrate` to {} (config's value {}; initial compliance \
         {:.5e} mm/N, matched to {:.1e}).\n",
        c.field,
        c.calibrated,
        c.target.unit(),
        run.exp_label,
        c.nominal,
        c.record_compliance_mm_per_n,
        c.relative_mismatch
    );
    // the record up to its peak load, where the initial line and the model's lines are read
    let peak = run.points.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
    let f_max = peak.map_or(0.0, |p| p.1);
    let shown: Vec<(f64, f64)> = run
        .points
        .iter()
        .copied()
        .filter(|p| peak.is_none_or(|q| p.0 <= q.0))
        .collect();
    let line = &run.line;
    let window: Vec<(f64, f64)> = (run.points.iter().copied())
        .filter(|p| p.0 <= line.opening_window_mm[1] && (line.load_window_n[0]..=line.load_window_n[1]).contains(&p.1))
        .collect();
    let value = |v: f64| match c.target {
        CalibrationTarget::Modulus => format!("E = {v:.0} MPa"),
        CalibrationTarget::CrackLength => format!("a₀ = {v:.2} mm"),
    };
    let chart = Chart::new(
        format!("calibration of {}: {}", c.target.name(), run.exp_label),
        "load-line opening δ₁ + δ₂ [mm]",
        "load F [N]",
    )
    .with(Series::new("record (cleaned)", shown, Style::Markers))
    .with(Series::new(
        format!("initial line, R² = {:.4} ({} rows)", line.r2, line.rows),
        window,
        Style::LineMarkers,
    ))
    .with(Series::new(
        format!("model at the config's {}", value(c.nominal)),
        compliance_line(line.intercept_mm, c.nominal_compliance_mm_per_n, f_max),
        Style::Dashed,
    ))
    .with(Series::new(
        format!("model at the calibrated {}", value(c.calibrated)),
        compliance_line(line.intercept_mm, c.calibrated_compliance_mm_per_n, f_max),
        Style::Line,
    ));
    let record = super::cleaning_chart(
        &format!("{}: the record and what the cleaning removed", run.exp_label),
        &run.raw,
        &run.kept_lines,
        &run.points,
    );
    write_file(dir, "calibration.json", &json)?;
    write_file(dir, "calibrated.toml", &(header + &toml))?;
    chart.save(&dir.join("calibration.png"), (900, 600))?;
    record.save(&dir.join("record.png"), (900, 600))?;
    Ok(())
}
