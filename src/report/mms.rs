//! Files of the MMS study (`czm-fit verify mms`) and of its sensitivity study.
use std::path::Path;

use super::{csv, write_file, ReportError};
use crate::plot::{Chart, Scale, Series, Style};
use crate::verify::{MmsProfiles, MmsStudy, SensitivityRow};

fn label(level: &crate::verify::MmsLevel) -> String {
    format!("{}×{}", level.nx, level.ny)
}

/// Writes `summary.json`, `fig3_u2.csv`, `fig3_s11.csv`, `fig3_s12.csv`, `fig3.png` and
/// `convergence.png` into `dir`. `profiles[k]` belongs to `study.levels[k]`.
pub fn write_mms_study(dir: &Path, study: &MmsStudy, profiles: &[MmsProfiles]) -> Result<(), ReportError> {
    let summary = serde_json::to_string_pretty(study).map_err(|source| ReportError::Json {
        what: "MMS summary",
        source,
    })?;
    let exact = MmsProfiles::exact();
    let names: Vec<String> = study.levels.iter().map(label).collect();
    let table = |x_name: &str, x: &[f64], exact_col: &[f64], pick: &dyn Fn(&MmsProfiles) -> &Vec<f64>, q: &str| {
        let mut header = vec![x_name.to_string(), format!("{q}_exact")];
        header.extend(study.levels.iter().map(|l| format!("{q}_{}x{}", l.nx, l.ny)));
        let rows = (0..x.len()).map(|i| {
            let mut r = vec![x[i], exact_col[i]];
            r.extend(profiles.iter().map(|p| pick(p)[i]));
            r
        });
        csv(&header, rows)
    };
    let (x1, x2) = (MmsProfiles::x1(), MmsProfiles::x2());
    let u2_csv = table("x1", &x1, &exact.u2, &|p| &p.u2, "u2");
    let s11_csv = table("x2", &x2, &exact.s11, &|p| &p.s11, "s11");
    let s12_csv = table("x2", &x2, &exact.s12, &|p| &p.s12, "s12");

    let profile_chart = |title: &str,
                         xl: &str,
                         yl: &str,
                         x: &[f64],
                         ex: &[f64],
                         pick: &dyn Fn(&MmsProfiles) -> &Vec<f64>,
                         swap: bool| {
        let pts = |v: &[f64]| -> Vec<(f64, f64)> {
            x.iter()
                .zip(v)
                .map(|(&a, &b)| if swap { (b, a) } else { (a, b) })
                .collect()
        };
        let mut chart = Chart::new(title, xl, yl).with(Series::new("exact (Eq. 4.1)", pts(ex), Style::Line));
        for (p, name) in profiles.iter().zip(&names).take(3) {
            chart = chart.with(Series::new(name.clone(), pts(pick(p)), Style::Markers));
        }
        chart
    };
    let fig_u2 = profile_chart(
        "Fig. 3a analogue: u₂ along x₂ = H/2",
        "x₁ [mm]",
        "u₂ [mm]",
        &x1,
        &exact.u2,
        &|p| &p.u2,
        false,
    );
    let fig_s11 = profile_chart(
        "Fig. 3b analogue: σ₁₁ along x₁ = L/2",
        "σ₁₁ [MPa]",
        "x₂ [mm]",
        &x2,
        &exact.s11,
        &|p| &p.s11,
        true,
    );
    let fig_s12 = profile_chart(
        "Fig. 3c analogue: σ₁₂ along x₁ = L/2",
        "σ₁₂ [MPa]",
        "x₂ [mm]",
        &x2,
        &exact.s12,
        &|p| &p.s12,
        true,
    );
    // the halving chain as lines (its rates are the study's), the paper's other grids as
    // markers: 21 × 9 and 21 × 11 share dx and differ in dy
    let h = |l: &crate::verify::MmsLevel| 10.0 / (l.nx - 1) as f64;
    let (chain, others): (Vec<_>, Vec<_>) =
        (study.levels.iter()).partition(|l| crate::verify::HALVING_CHAIN.contains(&[l.nx, l.ny]));
    let points = |levels: &[&crate::verify::MmsLevel], error: fn(&crate::verify::MmsLevel) -> f64| {
        levels.iter().map(|l| (h(l), error(l))).collect::<Vec<_>>()
    };
    let u: fn(&crate::verify::MmsLevel) -> f64 = |l| l.errors.err_u_l2;
    let sigma: fn(&crate::verify::MmsLevel) -> f64 = |l| l.errors.err_sigma_l2;
    let grids = others.iter().map(|l| label(l)).collect::<Vec<_>>().join(", ");
    let mut conv = Chart::new(
        "MMS convergence (relative L2 errors)",
        "particle spacing dx [mm]",
        "relative L2 error",
    )
    .scales(Scale::Log, Scale::Log);
    for (levels, which, style) in [
        (&chain, "halving chain".to_string(), Style::LineMarkers),
        (&others, grids, Style::Markers),
    ] {
        if levels.is_empty() {
            continue;
        }
        for (name, error) in [("u", u), ("σ", sigma)] {
            conv = conv.with(Series::new(format!("{name}, {which}"), points(levels, error), style));
        }
    }

    write_file(dir, "summary.json", &summary)?;
    write_file(dir, "fig3_u2.csv", &u2_csv)?;
    write_file(dir, "fig3_s11.csv", &s11_csv)?;
    write_file(dir, "fig3_s12.csv", &s12_csv)?;
    fig_u2.save(&dir.join("fig3_u2.png"), (900, 560))?;
    fig_s11.save(&dir.join("fig3_s11.png"), (900, 560))?;
    fig_s12.save(&dir.join("fig3_s12.png"), (900, 560))?;
    conv.save(&dir.join("convergence.png"), (900, 560))?;
    Ok(())
}

/// Writes `sensitivity.json` and `sensitivity.csv` (one line per variation and grid).
pub fn write_sensitivity(dir: &Path, rows: &[SensitivityRow]) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(rows).map_err(|source| ReportError::Json {
        what: "sensitivity",
        source,
    })?;
    let mut text = String::from("parameter,value,nx,ny,err_u_l2,err_sigma_l2,seconds,nnz\n");
    for r in rows {
        for l in &r.levels {
            text.push_str(&format!(
                "{},{},{},{},{:e},{:e},{:.4},{}\n",
                r.parameter, r.value, l.nx, l.ny, l.errors.err_u_l2, l.errors.err_sigma_l2, l.seconds, l.assembly.nnz
            ));
        }
    }
    write_file(dir, "sensitivity.json", &json)?;
    write_file(dir, "sensitivity.csv", &text)?;
    Ok(())
}
