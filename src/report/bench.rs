//! Files of the benchmarks: `results/bench/<name>.csv` and the time-against-error figure.
use std::path::Path;

use super::{csv_field, write_file, ReportError};
use crate::bench::identification::IdentificationRun;
use crate::bench::stress::StressOutcome;
use crate::bench::LadderRun;
use crate::plot::{save_panels, Chart, Scale, Series, Style};
use crate::workflow::{CoverageFit, CoverageRun};

/// Writes `<name>.csv` (one row per case and level) and `<name>.png`: log time of a curve
/// from scratch against log |peak error| vs the case's finest level (the finest itself,
/// error 0 by definition, is left out of the figure) and, when the ladders have a reference,
/// a second panel against E_f (Eq. 5.2) vs the independent reference.
pub fn write_ladders(
    dir: &Path,
    name: &str,
    title: &str,
    cases: &[(String, Vec<LadderRun>)],
) -> Result<(), ReportError> {
    let mut csv = String::from(
        "case,dx,dy,dx_path,dxc,particles,dofs,interface_unknowns,seconds_setup,seconds_run,seconds_second_run,seconds_total,steps,newton_iterations,peak_load_N,peak_error_vs_finest,e_f_vs_finest,peak_error_vs_reference,e_f_vs_reference,energy_balance_error\n",
    );
    let mut chart = Chart::new(
        title,
        "time of one curve from scratch (setup + run) [s]",
        "|peak-load error| against the finest level",
    )
    .scales(Scale::Log, Scale::Log);
    let mut against_reference = Chart::new(
        format!("{title}: E_f against the independent reference"),
        "time of one curve from scratch (setup + run) [s]",
        "E_f (Eq. 5.2) against the reference",
    )
    .scales(Scale::Log, Scale::Log);
    let mut has_reference = false;
    for (case, runs) in cases {
        for r in runs {
            let l = &r.level;
            csv.push_str(&format!(
                "{case},{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{},{},{:.4},{:e},{:e},{:e},{:e},{:e}\n",
                l.adherend[0],
                l.adherend[1],
                l.crack_path_dx,
                l.cohesive,
                r.setup.n_particles,
                r.setup.n_dofs,
                r.setup.n_interface,
                r.seconds_setup,
                r.seconds_run,
                r.seconds_second_run,
                r.seconds_total(),
                r.stats.steps,
                r.stats.newton_iterations,
                r.peak_load_n,
                r.peak_error_vs_finest,
                r.e_f_vs_finest,
                r.peak_error_vs_reference,
                r.e_f_vs_reference,
                r.energy_balance_error
            ));
        }
        // the finest run itself (error 0 by definition) is left out
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.peak_error_vs_finest != 0.0 && r.peak_error_vs_finest.is_finite())
            .map(|r| (r.seconds_total(), r.peak_error_vs_finest.abs().max(1e-6)))
            .collect();
        chart = chart.with(Series::new(case.clone(), pts, Style::LineMarkers));
        let default: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.is_config_default && r.peak_error_vs_finest.is_finite())
            .map(|r| (r.seconds_total(), r.front_error().max(1e-6)))
            .collect();
        if !default.is_empty() {
            chart = chart.with(Series::new(format!("{case}: shipped default"), default, Style::Markers));
        }
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.e_f_vs_reference.is_finite())
            .map(|r| (r.seconds_total(), r.e_f_vs_reference.max(1e-6)))
            .collect();
        has_reference |= !pts.is_empty();
        against_reference = against_reference.with(Series::new(case.clone(), pts, Style::LineMarkers));
    }
    write_file(dir, &format!("{name}.csv"), &csv)?;
    let path = dir.join(format!("{name}.png"));
    if has_reference {
        save_panels(&[chart, against_reference], &path, (900, 1100))?;
    } else {
        chart.save(&path, (900, 600))?;
    }
    Ok(())
}

/// Writes `stress.json` (every outcome) and `stress.csv` (one row per case).
pub fn write_stress(dir: &Path, outcomes: &[StressOutcome]) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(outcomes).map_err(|source| ReportError::Json {
        what: "stress outcomes",
        source,
    })?;
    write_file(dir, "stress.json", &json)?;
    let mut csv = String::from(
        "case,what,reference,peak_load_N,peak_difference,e_f,energy_balance_error,seconds,passed,error,warning\n",
    );
    let quoted = |s: &str| format!("\"{}\"", s.replace('"', "'"));
    for o in outcomes {
        csv.push_str(&format!(
            "{},{},{:?},{:.4},{:e},{:e},{:e},{:.3},{},{},{}\n",
            o.name,
            quoted(&o.what),
            o.reference,
            o.peak_load_n,
            o.peak_difference,
            o.e_f,
            o.energy_balance_error,
            o.seconds,
            o.passed,
            quoted(o.error.as_deref().unwrap_or("")),
            quoted(o.warning.as_deref().unwrap_or(""))
        ));
    }
    write_file(dir, "stress.csv", &csv)?;
    Ok(())
}

/// Writes `<name>.csv` (one row per case, level and λ) and `<name>.png`: log time of the
/// whole identification against log of the largest relative parameter difference (τ_cr,
/// K₀; and τ_cr alone in a second panel) against the finest graded level's fit.
pub fn write_identification(
    dir: &Path,
    name: &str,
    title: &str,
    cases: &[(String, Vec<IdentificationRun>)],
) -> Result<(), ReportError> {
    let mut csv = String::from(
        "case,level,particles_or_nodes,seconds_setup,seconds_fit,seconds_total,forward_runs,lambda,tau_cr_MPa,k0_N_per_mm3,y,e_f,tau_error,k0_error\n",
    );
    let axis = "time of the identification from scratch (setup + fits) [s]";
    let mut both =
        Chart::new(title, axis, "max |Δτ|/τ*, |ΔK₀|/K₀* against the finest graded fit").scales(Scale::Log, Scale::Log);
    let mut tau = Chart::new(
        format!("{title}: τ_cr alone"),
        axis,
        "max |Δτ_cr|/τ_cr* against the finest graded fit",
    )
    .scales(Scale::Log, Scale::Log);
    for (case, runs) in cases {
        for r in runs {
            for o in &r.optima {
                csv.push_str(&format!(
                    "{case},{},{},{:.4},{:.4},{:.4},{},{},{:.6},{:.3},{:e},{:e},{:e},{:e}\n",
                    csv_field(&r.level.label()),
                    r.size,
                    r.seconds_setup,
                    r.seconds_fit,
                    r.seconds_total(),
                    r.forward_runs,
                    o.lambda,
                    o.tau_cr_mpa,
                    o.k0_n_per_mm3,
                    o.y,
                    o.e_f,
                    o.tau_error,
                    o.k0_error
                ));
            }
        }
        // the reference level itself (error 0 by definition) is left out
        let points = |f: &dyn Fn(&IdentificationRun) -> f64| -> Vec<(f64, f64)> {
            runs.iter()
                .filter(|r| f(r) > 0.0 && f(r).is_finite())
                .map(|r| (r.seconds_total(), f(r).max(1e-6)))
                .collect()
        };
        both = both.with(Series::new(
            case.clone(),
            points(&|r| r.parameter_error()),
            Style::LineMarkers,
        ));
        tau = tau.with(Series::new(
            case.clone(),
            points(&|r| r.tau_error()),
            Style::LineMarkers,
        ));
    }
    write_file(dir, &format!("{name}.csv"), &csv)?;
    save_panels(&[both, tau], &dir.join(format!("{name}.png")), (900, 1100))?;
    Ok(())
}

/// Writes the coverage study (`czm-fit bench uncertainty`): `coverage.csv` and `coverage.md`
/// (per noise level and parameter: coverage, its standard error, the median half-width),
/// `coverage.json` (every fit) and `coverage.png` (per parameter, each record's 95 %
/// interval relative to the truth, records sorted by their estimate); returns the table.
pub fn write_coverage(dir: &Path, run: &CoverageRun) -> Result<String, ReportError> {
    let mut csv =
        String::from("noise,parameter,truth,covered,fits,coverage,standard_error,median_half_width,one_sided\n");
    let mut md = String::from(
        "| σ | parameter | truth | coverage of the 95 % intervals | ± (binomial) | median half-width | one-sided |\n|---|---|---|---|---|---|---|\n",
    );
    for r in &run.rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{:.4},{:.4},{:.4},{}\n",
            r.noise,
            r.parameter,
            r.truth,
            r.covered,
            r.fits,
            r.coverage,
            r.standard_error,
            r.median_half_width,
            r.one_sided
        ));
        md.push_str(&format!(
            "| {} | {} | {} | {}/{} = {:.1} % | {:.1} % | {:.1} % | {} |\n",
            r.noise,
            r.parameter,
            r.truth,
            r.covered,
            r.fits,
            100.0 * r.coverage,
            100.0 * r.standard_error,
            100.0 * r.median_half_width,
            r.one_sided
        ));
    }
    let json = serde_json::to_string_pretty(run).map_err(|source| ReportError::Json {
        what: "coverage",
        source,
    })?;
    let mut names: Vec<&String> = Vec::new();
    for r in &run.rows {
        if !names.contains(&&r.parameter) {
            names.push(&r.parameter);
        }
    }
    let mut panels = Vec::new();
    for (j, name) in names.iter().enumerate() {
        let truth = run.rows.iter().find(|r| &r.parameter == *name).map_or(1.0, |r| r.truth);
        let mut chart = Chart::new(
            format!("95 % intervals of {name} per record, relative to the truth"),
            "record (sorted by the estimate within its noise level)",
            format!("{name} / truth"),
        );
        let mut x = 0.0;
        for &noise in &run.job.noise {
            let mut level: Vec<&CoverageFit> = run.fits.iter().filter(|f| f.noise == noise).collect();
            level.sort_by(|a, b| a.estimate.values[j].total_cmp(&b.estimate.values[j]));
            let (mut lo, mut hi, mut est) = (Vec::new(), Vec::new(), Vec::new());
            for f in level {
                x += 1.0;
                let [a, b] = f.intervals[j];
                lo.extend(a.map(|a| (x, a / truth)));
                hi.extend(b.map(|b| (x, b / truth)));
                est.push((x, f.estimate.values[j] / truth));
            }
            chart = chart
                .with(Series::new(format!("σ = {noise}: estimate"), est, Style::Markers))
                .with(Series::new(format!("σ = {noise}: 95 % lower end"), lo, Style::Line))
                .with(Series::new(format!("σ = {noise}: 95 % upper end"), hi, Style::Line));
        }
        chart = chart.with(Series::new("truth", vec![(0.0, 1.0), (x + 1.0, 1.0)], Style::Dashed));
        panels.push(chart);
    }
    write_file(dir, "coverage.csv", &csv)?;
    write_file(dir, "coverage.md", &md)?;
    write_file(dir, "coverage.json", &json)?;
    save_panels(
        &panels,
        &dir.join("coverage.png"),
        (900, 500 * panels.len().max(1) as u32),
    )?;
    Ok(md)
}
