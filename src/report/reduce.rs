//! Files of a `reduce` run: `summary.json`, `r_curve.csv` and the figures (Figs. 2,
//! R-curve, 16).
//!
//! Nothing is written until every file has been read and reduced; the command writes into
//! the staging folder of its [`super::OutputFolder`], so an error leaves no half-done set
//! and a later mode I run leaves no `locus.png` of an earlier mixed one.
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::io::IoError;
use crate::plot::{Chart, Series, Style};
use crate::reduction::Mode;
use crate::workflow::ReduceRun;

/// Builds the `r_curve.csv` table: one row per record with a crack length.
fn r_curve_table(run: &ReduceRun) -> Result<DataFrame, PolarsError> {
    let mut extra_names: Vec<String> = Vec::new();
    for e in run.extras.iter().flatten() {
        if !extra_names.contains(&e.name) {
            extra_names.push(e.name.clone());
        }
    }
    let rows: Vec<(usize, usize)> = run
        .reductions
        .iter()
        .enumerate()
        .flat_map(|(s, r)| (0..r.points.len()).map(move |k| (s, k)))
        .collect();
    let pt = |&(s, k): &(usize, usize)| &run.reductions[s].points[k];
    let f = |name: &str, g: &dyn Fn(&(usize, usize)) -> f64| {
        Column::new(name.into(), rows.iter().map(g).collect::<Vec<f64>>())
    };
    let mut cols = vec![
        Column::new(
            "specimen".into(),
            rows.iter()
                .map(|&(s, _)| run.reductions[s].specimen.clone())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "line".into(),
            rows.iter().map(|r| pt(r).line as u64).collect::<Vec<_>>(),
        ),
        f("crack_length_mm", &|r| pt(r).a),
        f("opening_mm", &|r| pt(r).opening),
        f("f_i_N", &|r| pt(r).f_i),
        f("f_ii_N", &|r| pt(r).f_ii),
        f("compliance_mm_per_N", &|r| {
            if pt(r).f_i != 0.0 {
                pt(r).opening / pt(r).f_i
            } else {
                f64::NAN
            }
        }),
        f("delta_mm", &|&(s, _)| run.reductions[s].delta),
        f("g_i_n_per_mm", &|r| pt(r).g_i),
        f("g_ii_n_per_mm", &|r| pt(r).g_ii),
        f("g_total_n_per_mm", &|r| pt(r).g_total()),
        f("psi_deg", &|r| pt(r).psi_deg),
        Column::new(
            "propagating".into(),
            rows.iter().map(|r| pt(r).propagating).collect::<Vec<_>>(),
        ),
        Column::new(
            "plateau".into(),
            rows.iter().map(|r| pt(r).in_plateau).collect::<Vec<_>>(),
        ),
    ];
    if let Some(l) = &run.locus {
        cols.push(f("locus_g_total_n_per_mm", &|r| l.g_total(pt(r).psi_deg)));
        cols.push(f("locus_deviation", &|r| l.deviation(pt(r).psi_deg, pt(r).g_total())));
    }
    for name in &extra_names {
        let values: Vec<Option<String>> = rows
            .iter()
            .map(|&(s, k)| {
                let rec = run.reductions[s].points[k].record;
                run.extras[s]
                    .iter()
                    .find(|e| &e.name == name)
                    .and_then(|e| e.values[rec].clone())
            })
            .collect();
        cols.push(Column::new(format!("input_{name}").into(), values));
    }
    DataFrame::new(rows.len(), cols)
}

/// The crack length a quarter of the way along a specimen's propagation records (where the
/// initiation line of the R-curve figure ends).
fn pts_end(r: &crate::reduction::SpecimenReduction) -> Option<f64> {
    let a: Vec<f64> = r.points.iter().filter(|p| p.propagating).map(|p| p.a).collect();
    Some(a.first()? + 0.25 * (a.last()? - a.first()?))
}

/// The three figures: (file name, chart). The locus figure only with mixed or mode II data.
fn charts(run: &ReduceRun) -> Vec<(&'static str, Chart)> {
    let mut fig2 = Chart::new(
        "Crack-length correction (Fig. 2)",
        "crack length a [mm]",
        "C^(1/3) [(mm/N)^(1/3)]",
    );
    let mut rc = Chart::new("Resistance curve", "crack length a [mm]", "G [N/mm]").y_from_zero();
    for r in &run.reductions {
        // The compliance records: the fit records, or (Δ given) the propagation records.
        let pts: Vec<(f64, f64)> = r
            .points
            .iter()
            .filter(|p| p.propagating && p.f_i > 0.0)
            .map(|p| (p.a, (p.opening / p.f_i).cbrt()))
            .collect();
        if !pts.is_empty() {
            fig2 = fig2.with(Series::new(format!("{} records", r.specimen), pts, Style::Markers));
        }
        if let Some(fit) = &r.fit {
            let a_max = r.fit_points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
            let line = |a: f64| fit.line.slope * a + fit.line.intercept;
            let label = format!("{} fit: Δ = {:.2} mm, R² = {:.5}", r.specimen, fit.delta, fit.line.r2);
            fig2 = fig2.with(Series::new(
                label,
                vec![(-fit.delta, 0.0), (a_max, line(a_max))],
                Style::Dashed,
            ));
        }
        let (name, g): (&str, fn(&crate::reduction::ReducedPoint) -> f64) = match r.mode {
            Mode::ModeI => ("G_I", |p| p.g_i),
            Mode::ModeII => ("G_II", |p| p.g_ii),
            Mode::Mixed => ("G_total", |p| p.g_total()),
        };
        let pts: Vec<(f64, f64)> = r.points.iter().filter(|p| p.propagating).map(|p| (p.a, g(p))).collect();
        rc = rc.with(Series::new(format!("{} {name}", r.specimen), pts, Style::Markers));
        let plateau: Vec<f64> = r.points.iter().filter(|p| p.in_plateau).map(|p| p.a).collect();
        if let (Some(a0), Some(a1)) = (plateau.first(), plateau.last()) {
            let m = match r.mode {
                Mode::ModeI => r.plateau_g_i.mean,
                Mode::ModeII => r.plateau_g_ii.mean,
                Mode::Mixed => r.plateau_g_total.mean,
            };
            let label = format!("{} plateau mean {m:.4} N/mm", r.specimen);
            rc = rc.with(Series::new(label, vec![(*a0, m), (*a1, m)], Style::Line));
        }
        // the initiation values (docs/reduce.md), dashed over the first crack growth
        let first = r.initiation.first_growth;
        let end = pts_end(r).unwrap_or(first.crack_length_mm);
        let label = format!("{} initiation (first growth) {:.4} N/mm", r.specimen, first.g_n_per_mm);
        rc = rc.with(Series::new(
            label,
            vec![(first.crack_length_mm, first.g_n_per_mm), (end, first.g_n_per_mm)],
            Style::Dashed,
        ));
    }
    let mut out = vec![("r_curve.png", rc)];
    if !fig2.series.is_empty() {
        out.insert(0, ("fig2_compliance.png", fig2));
    }
    if run.reductions.iter().any(|r| r.mode != Mode::ModeI) {
        let mut lc = Chart::new(
            "Mixed-mode failure locus (Fig. 16)",
            "mode mixity Ψ [deg]",
            "G_total [N/mm]",
        );
        for r in &run.reductions {
            let pts = r
                .points
                .iter()
                .filter(|p| p.propagating)
                .map(|p| (p.psi_deg, p.g_total()))
                .collect();
            lc = lc.with(Series::new(format!("{} records", r.specimen), pts, Style::Markers));
        }
        if let Some(l) = &run.locus {
            let mut curve = Vec::new();
            l.curve_into(&mut curve, 91);
            let label = format!("Eq. 6.1: G_Ic {:.4}, G_IIc {:.4} N/mm", l.g_ic, l.g_iic);
            lc = lc.with(Series::new(label, curve, Style::Dashed));
        }
        out.push(("locus.png", lc));
    }
    out
}

/// Writes `summary.json`, `r_curve.csv` and the PNG figures into `out_dir` (created if
/// needed). Returns the files written.
///
/// # Errors
/// [`IoError::Write`].
pub fn write_reduce_outputs(run: &ReduceRun, out_dir: &Path) -> Result<Vec<PathBuf>, IoError> {
    let werr = |p: &Path, m: String| IoError::Write {
        file: p.display().to_string(),
        message: m,
    };
    std::fs::create_dir_all(out_dir).map_err(|e| werr(out_dir, e.to_string()))?;
    let mut written = Vec::new();
    let json = serde_json::to_string_pretty(&run.summary).map_err(|e| werr(out_dir, e.to_string()))?;
    let p = out_dir.join("summary.json");
    std::fs::write(&p, json + "\n").map_err(|e| werr(&p, e.to_string()))?;
    written.push(p);
    let p = out_dir.join("r_curve.csv");
    let mut df = r_curve_table(run).map_err(|e| werr(&p, e.to_string()))?;
    let file = std::fs::File::create(&p).map_err(|e| werr(&p, e.to_string()))?;
    CsvWriter::new(file)
        .include_header(true)
        .finish(&mut df)
        .map_err(|e| werr(&p, e.to_string()))?;
    written.push(p);
    for (name, chart) in charts(run) {
        let p = out_dir.join(name);
        chart.save(&p, (900, 640)).map_err(|e| werr(&p, e.to_string()))?;
        written.push(p);
    }
    Ok(written)
}
