//! Files of forward runs: `czm-fit simulate`, `verify cohesive`, `verify pirondi`.
use std::path::Path;

use serde::Serialize;

use super::{write_file, ReportError};
use crate::plot::{Chart, Series, Style};
use crate::solver::{Curve, SetupStats};
use crate::verify::{DistributionRun, PatchCurve};

/// `curve.csv` text: one line per converged step.
pub fn curve_csv(curve: &Curve) -> String {
    let mut s = String::from(
        "displacement_mm,load_N,crack_length_mm,process_zone_mm,t_stress_MPa,dissipated_energy_Nmm,external_work_Nmm,newton_iterations,path_controlled,delta1_mm,delta2_mm,load1_N,load2_N\n",
    );
    for p in &curve.points {
        s.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e},{:e},{:e},{:e}\n",
            p.displacement_mm,
            p.load_n,
            p.crack_length_mm,
            p.process_zone_mm,
            p.t_stress_mpa,
            p.dissipated_nmm,
            p.external_work_nmm,
            p.newton_iterations,
            u8::from(p.path_controlled),
            p.delta1_mm,
            p.delta2_mm,
            p.load_n,
            p.load2_n
        ));
    }
    s
}

/// Summary of a simulation.
#[derive(Clone, Debug, Serialize)]
pub struct SimulationSummary {
    /// Config file.
    pub config: String,
    /// τ_cr, K₀, G_Ic used.
    pub tau_mpa: f64,
    /// K₀ [N/mm³].
    pub k0_n_per_mm3: f64,
    /// G_Ic [N/mm].
    pub g_ic_n_per_mm: f64,
    /// Peak load [N].
    pub peak_load_n: f64,
    /// Opening at the peak [mm].
    pub opening_at_peak_mm: f64,
    /// Final crack length from the load line [mm].
    pub final_crack_length_mm: f64,
    /// Largest energy-balance error |W − ½Fδ − D|/W.
    pub energy_balance_error: f64,
    /// Setup sizes and timings (particles, DOFs, interface unknowns).
    pub setup: SetupStats,
    /// Solver statistics (steps, Newton iterations, cutbacks, seconds).
    pub run: crate::solver::RunStats,
    /// Setup seconds.
    pub seconds_setup: f64,
    /// Run seconds (parameter setup and stepping).
    pub seconds_run: f64,
}

fn curve_chart(title: &str, curves: &[(&str, &Curve)], reference: Option<(&str, &[(f64, f64)])>) -> Chart {
    let mut chart = Chart::new(title, "load-line opening δ₁ + δ₂ [mm]", "load F [N]");
    if let Some((name, pts)) = reference {
        chart = chart.with(Series::new(name, pts.to_vec(), Style::Dashed));
    }
    for (name, c) in curves {
        chart = chart.with(Series::new(
            *name,
            c.points.iter().map(|p| (p.displacement_mm, p.load_n)).collect(),
            Style::Line,
        ));
    }
    chart
}

/// Writes `curve.csv`, `summary.json` and `curve.png` (with `reference` dashed, if given).
pub fn write_simulation(
    dir: &Path,
    summary: &SimulationSummary,
    curve: &Curve,
    reference: Option<(&str, &[(f64, f64)])>,
) -> Result<(), ReportError> {
    let json = serde_json::to_string_pretty(summary).map_err(|source| ReportError::Json {
        what: "simulation summary",
        source,
    })?;
    let chart = curve_chart("DCB load–displacement curve", &[("SSPH/MLPG", curve)], reference);
    write_file(dir, "curve.csv", &curve_csv(curve))?;
    write_file(dir, "summary.json", &json)?;
    chart.save(&dir.join("curve.png"), (900, 600))?;
    // Figs. 13–14 analogues once the crack grows: load and T-stress against crack length
    let growing: Vec<_> = curve
        .points
        .iter()
        .filter(|p| p.crack_length_mm > curve.points[0].crack_length_mm)
        .collect();
    if growing.len() >= 2 {
        Chart::new(
            "Fig. 13 analogue: load against crack length",
            "crack length from the load line [mm]",
            "load F [N]",
        )
        .with(Series::new(
            "SSPH/MLPG",
            growing.iter().map(|p| (p.crack_length_mm, p.load_n)).collect(),
            Style::Line,
        ))
        .save(&dir.join("load_vs_crack.png"), (900, 600))?;
        let t: Vec<(f64, f64)> = growing
            .iter()
            .filter(|p| p.t_stress_mpa.is_finite())
            .map(|p| (p.crack_length_mm, p.t_stress_mpa))
            .collect();
        if t.len() >= 2 {
            Chart::new(
                "Fig. 14 analogue: T-stress (σ₁₁ 0.01 mm ahead of the tip)",
                "crack length from the load line [mm]",
                "σ₁₁ [MPa]",
            )
            .with(Series::new("SSPH/MLPG", t, Style::Line))
            .save(&dir.join("t_stress.png"), (900, 600))?;
        }
    }
    Ok(())
}

/// Summary of the cohesive patch test.
#[derive(Clone, Debug, Serialize)]
struct PatchSummary {
    max_rel_error_mode1: f64,
    max_rel_error_mode2: f64,
    definition: &'static str,
}

/// Writes `curve_mode1.csv`, `curve_mode2.csv`, `summary.json` and `fig5.png`.
pub fn write_cohesive_patch(dir: &Path, mode1: &PatchCurve, mode2: &PatchCurve) -> Result<(), ReportError> {
    let summary = PatchSummary {
        max_rel_error_mode1: mode1.max_rel_error,
        max_rel_error_mode2: mode2.max_rel_error,
        definition: "max over steps of |reaction per unit area − law(separation)| / τ_cr",
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|source| ReportError::Json {
        what: "patch summary",
        source,
    })?;
    let table = |c: &PatchCurve| {
        let mut s = String::from("separation_mm,reaction_per_area_MPa,law_MPa\n");
        for k in 0..c.separation_mm.len() {
            s.push_str(&format!(
                "{:e},{:e},{:e}\n",
                c.separation_mm[k], c.traction_mpa[k], c.law_mpa[k]
            ));
        }
        s
    };
    let pts = |x: &[f64], y: &[f64]| x.iter().copied().zip(y.iter().copied()).collect::<Vec<_>>();
    let chart = Chart::new(
        "Fig. 5 analogue: cohesive patch test",
        "separation [mm]",
        "reaction / area [MPa]",
    )
    .with(Series::new(
        "mode I, law",
        pts(&mode1.separation_mm, &mode1.law_mpa),
        Style::Line,
    ))
    .with(Series::new(
        "mode I, computed",
        pts(&mode1.separation_mm, &mode1.traction_mpa),
        Style::Markers,
    ))
    .with(Series::new(
        "mode II, law",
        pts(&mode2.separation_mm, &mode2.law_mpa),
        Style::Line,
    ))
    .with(Series::new(
        "mode II, computed",
        pts(&mode2.separation_mm, &mode2.traction_mpa),
        Style::Markers,
    ));
    write_file(dir, "curve_mode1.csv", &table(mode1))?;
    write_file(dir, "curve_mode2.csv", &table(mode2))?;
    write_file(dir, "summary.json", &json)?;
    chart.save(&dir.join("fig5.png"), (900, 600))?;
    Ok(())
}

/// Writes `curve_<name>.csv` per distribution, `summary.json` and `fig6.png`.
pub fn write_pirondi(
    dir: &Path,
    runs: &[DistributionRun],
    reference: &[(f64, f64)],
    reference_peak_n: f64,
) -> Result<(), ReportError> {
    #[derive(Serialize)]
    struct Summary<'a> {
        reference_peak_load_n: f64,
        distributions: &'a [DistributionRun],
    }
    let json = serde_json::to_string_pretty(&Summary {
        reference_peak_load_n: reference_peak_n,
        distributions: runs,
    })
    .map_err(|source| ReportError::Json {
        what: "pirondi summary",
        source,
    })?;
    let names: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "{} (dx {}, dy {}, dxc {})",
                r.name, r.spacing[0], r.spacing[1], r.spacing[2]
            )
        })
        .collect();
    let curves: Vec<(&str, &Curve)> = names.iter().zip(runs).map(|(n, r)| (n.as_str(), &r.curve)).collect();
    let chart = curve_chart(
        "Fig. 6 analogue: Pirondi/Alfano DCB (B = 25 mm)",
        &curves,
        Some(("independent FE reference", reference)),
    );
    for r in runs {
        let mut s = String::from("displacement_mm,load_N\n");
        for p in &r.curve.points {
            s.push_str(&format!("{:e},{:e}\n", p.displacement_mm, p.load_n));
        }
        write_file(dir, &format!("curve_{}.csv", r.name), &s)?;
    }
    write_file(dir, "summary.json", &json)?;
    chart.save(&dir.join("fig6.png"), (900, 600))?;
    Ok(())
}
