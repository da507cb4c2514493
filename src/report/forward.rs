//! Files of forward runs: `czm-fit simulate`, `verify cohesive`, `verify pirondi`.
use std::path::Path;

use serde::Serialize;

use super::{write_file, ReportError};
use crate::analysis::{tip_mixity_deg, CurveMixity, StepMixity, GROWTH_WINDOW_MM};
use crate::plot::{save_panels, Chart, Scale, Series, Style};
use crate::reduction::{mixity_deg, Locus};
use crate::solver::{Abscissa, Curve, CurvePoint};
use crate::verify::{DistributionRun, PatchCurve};
use crate::workflow::SimulationSummary;

/// `curve.csv` text: one line per converged step; the CBT columns (`g_i_N_per_mm`,
/// `g_ii_N_per_mm`, `psi_deg`) are NaN when `mixity` is absent.
pub fn curve_csv(curve: &Curve, mixity: Option<&CurveMixity>) -> String {
    let mut s = String::from(
        "displacement_mm,load_N,crack_length_mm,process_zone_mm,t_stress_MPa,dissipated_energy_Nmm,external_work_Nmm,newton_iterations,path_controlled,delta1_mm,delta2_mm,load1_N,load2_N,g_i_N_per_mm,g_ii_N_per_mm,psi_deg,psi_tip_deg,dissipated_I_Nmm,dissipated_II_Nmm\n",
    );
    let none = StepMixity {
        g_i: f64::NAN,
        g_ii: f64::NAN,
        psi_deg: f64::NAN,
    };
    for (k, p) in curve.points.iter().enumerate() {
        let m = mixity.and_then(|m| m.steps.get(k)).unwrap_or(&none);
        s.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.opening_mm,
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
            p.load2_n,
            m.g_i,
            m.g_ii,
            m.psi_deg,
            tip_mixity_deg(p),
            p.dissipated_by_mode_nmm[0],
            p.dissipated_by_mode_nmm[1],
        ));
    }
    s
}

fn curve_chart(
    title: &str,
    abscissa: Abscissa,
    curves: &[(&str, &Curve)],
    reference: Option<(&str, &[(f64, f64)])>,
) -> Chart {
    let mut chart = Chart::new(title, abscissa.label(), "load F [N]");
    if let Some((name, pts)) = reference {
        chart = chart.with(Series::new(name, pts.to_vec(), Style::Dashed));
    }
    for (name, c) in curves {
        chart = chart.with(Series::new(*name, c.along(abscissa), Style::Line));
    }
    chart
}

/// The data of a simulation's files.
pub struct Simulation<'a> {
    /// Summary (summary.json).
    pub summary: &'a SimulationSummary,
    /// The curve.
    pub curve: &'a Curve,
    /// Its CBT mode mixity, if it could be reduced.
    pub mixity: Option<&'a CurveMixity>,
    /// Eq. 6.1 of the law's G_Ic, G_IIc.
    pub locus: &'a Locus,
    /// Specimen width B \[mm\].
    pub width_mm: f64,
    /// The law's opening traction against the opening (pure mode I, monotonic): `law.png`.
    pub law_curve: &'a [(f64, f64)],
    /// Its shear traction against the shear separation (pure mode II, monotonic), for a curve
    /// with a mode II part: a second panel of `law.png`.
    pub shear_law_curve: Option<&'a [(f64, f64)]>,
    /// The prediction band (`simulate --band`): `band.csv`, its edges drawn in `curve.png`.
    pub band: Option<&'a crate::analysis::PredictionBand>,
    /// The band's replicates' curves (`simulate --band --replicates`), drawn in `curve.png`
    /// under their fits' folder names (`summary.band.replicates.fits`).
    pub replicate_curves: &'a [Curve],
    /// The reference record's R-curve (a − a₀, G = G_I + G_II), drawn over the simulated one in
    /// `r_curve.png` ([`crate::workflow::RCurveComparison`]).
    pub reference_r_curve: Option<&'a [(f64, f64)]>,
}

/// File name of the converged part of a forward run that stopped early.
pub const PARTIAL_CURVE: &str = "partial_curve.csv";

/// `band.csv`: opening, load, its standard deviation, the 95 % coverage factor and the 95 %
/// edges (load ∓ factor × sd).
fn band_csv(band: &crate::analysis::PredictionBand) -> String {
    let mut s = String::from("opening_mm,load_n,sd_n,factor_95,lo_95_n,hi_95_n\n");
    for p in &band.points {
        let half = p.factor_95 * p.sd_n;
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            p.opening_mm,
            p.load_n,
            p.sd_n,
            p.factor_95,
            p.load_n - half,
            p.load_n + half
        ));
    }
    s
}

/// Writes `partial_curve.csv` (the columns of `curve.csv`, the CBT columns NaN): the
/// converged steps of a run that stopped early ([`crate::solver::RunError::partial_curve`]).
/// Nothing else is written. Returns the file's path.
pub fn write_partial_curve(dir: &Path, partial: &Curve) -> Result<std::path::PathBuf, ReportError> {
    write_file(dir, PARTIAL_CURVE, &curve_csv(partial, None))
}

/// `law.png`: the law's opening traction against the opening, its parameters in the legend;
/// a trilinear law gets a second panel on log axes, where its tip part (softening within a
/// few hundredths of a millimetre from tens of MPa) and its bridging tail (a few per cent of
/// that stress, to a failure opening tens of times further) each get their own decades.
fn write_law_figure(
    dir: &Path,
    summary: &SimulationSummary,
    law_curve: &[(f64, f64)],
    shear_law_curve: Option<&[(f64, f64)]>,
) -> Result<(), ReportError> {
    let parameters = |mode_ii: bool| -> String {
        (summary.law_parameters.iter())
            .filter(|(name, _)| name.contains("_ii") == mode_ii)
            .map(|(name, value)| format!("{name} {}", crate::doe::significant(*value)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let panel = |title: String, points: Vec<(f64, f64)>| {
        Chart::new(title, "opening δn [mm]", "traction tn [MPa]").with(Series::new(
            format!("{}: {}", summary.law, parameters(false)),
            points,
            Style::Line,
        ))
    };
    let linear = panel(format!("cohesive law ({}), mode I", summary.law), law_curve.to_vec());
    if let Some(shear) = shear_law_curve {
        let mode_ii = Chart::new(
            format!("cohesive law ({}), mode II", summary.law),
            "shear separation δs [mm]",
            "shear traction ts [MPa]",
        )
        .with(Series::new(
            format!("{}: {}", summary.law, parameters(true)),
            shear.to_vec(),
            Style::Line,
        ));
        save_panels(&[linear, mode_ii], &dir.join("law.png"), (900, 1000))?;
    } else if summary.law == "trilinear" {
        // tractions down to 10⁻³ of the peak: a power-law tail reaches 10⁻¹¹ near failure
        let peak = law_curve.iter().fold(0.0f64, |m, p| m.max(p.1));
        let visible = law_curve.iter().copied().filter(|p| p.1 >= 1e-3 * peak).collect();
        let log = panel("the same on log axes, tractions from 10⁻³ of the peak".into(), visible)
            .scales(Scale::Log, Scale::Log);
        save_panels(&[linear, log], &dir.join("law.png"), (900, 1000))?;
    } else {
        linear.save(&dir.join("law.png"), (900, 600))?;
    }
    Ok(())
}

/// Writes `curve.csv`, `summary.json` and `curve.png` (with `reference` dashed, if given);
/// once the crack grows, load and T-stress against crack length (Figs. 13–14), and for a
/// curve with a mode II part, Ψ and T-stress against crack length (Fig. 17) and G_total
/// against Ψ with Eq. 6.1 (Fig. 16).
pub fn write_simulation(
    dir: &Path,
    sim: &Simulation<'_>,
    reference: Option<(&str, &[(f64, f64)])>,
) -> Result<(), ReportError> {
    let (summary, curve) = (sim.summary, sim.curve);
    let json = serde_json::to_string_pretty(summary).map_err(|source| ReportError::Json {
        what: "simulation summary",
        source,
    })?;
    let model = if summary.model == "beam" {
        "beam model"
    } else {
        "SSPH/MLPG"
    };
    let abscissa = summary.abscissa;
    let mut chart = curve_chart("DCB load–displacement curve", abscissa, &[(model, curve)], reference);
    if let Some(band) = sim.band {
        // one series in one colour: the outline of the band, the lower edge out and the upper back
        let [mut outline, hi] = band.edges();
        outline.extend(hi.into_iter().rev());
        chart = chart.with(Series::new("95 % band", outline, Style::Line));
        write_file(dir, "band.csv", &band_csv(band))?;
    }
    let replicate_fits = (summary.band.as_ref())
        .and_then(|b| b.replicates.as_ref())
        .map_or(&[][..], |r| &r.fits);
    for (fit, replicate) in replicate_fits.iter().zip(sim.replicate_curves) {
        let path = Path::new(fit);
        let name = (path.parent().and_then(Path::file_name))
            .unwrap_or(path.as_os_str())
            .to_string_lossy();
        chart = chart.with(Series::new(
            format!("replicate {name}"),
            replicate.along(abscissa),
            Style::Line,
        ));
    }
    write_file(dir, "curve.csv", &curve_csv(curve, sim.mixity))?;
    write_file(dir, "summary.json", &json)?;
    chart.save(&dir.join("curve.png"), (900, 600))?;
    write_law_figure(dir, summary, sim.law_curve, sim.shear_law_curve)?;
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
            model,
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
            .with(Series::new(model, t, Style::Line))
            .save(&dir.join("t_stress.png"), (900, 600))?;
        }
        if let Some(m) = sim.mixity {
            let a0 = curve.points[0].crack_length_mm;
            let grown = || {
                (curve.points.iter().zip(&m.steps))
                    .filter(|(p, _)| p.crack_length_mm > a0)
                    .map(|(p, s)| (p.crack_length_mm - a0, s))
            };
            // a curve with a mode II part: G = G_I + G_II, and its two parts
            let mixed = grown().any(|(_, s)| s.g_ii != 0.0);
            let mut chart = if mixed {
                Chart::new(
                    "R-curve of the simulated curve (CBT, Eqs. 3.2–3.3)",
                    "crack extension a − a₀ [mm]",
                    "G [N/mm]",
                )
            } else {
                Chart::new(
                    "R-curve of the simulated curve (CBT, Eq. 3.2)",
                    "crack extension a − a₀ [mm]",
                    "G_I [N/mm]",
                )
            }
            .y_from_zero();
            if let Some(r) = sim.reference_r_curve {
                chart = chart.with(Series::new(
                    format!(
                        "reference record{} (CBT of its crack column)",
                        if mixed { ", G_I + G_II" } else { "" }
                    ),
                    r.to_vec(),
                    Style::Markers,
                ));
            }
            let total = grown().map(|(a, s)| (a, s.g_i + s.g_ii)).collect();
            chart = chart.with(Series::new(
                if mixed {
                    "simulated curve, G_I + G_II"
                } else {
                    "CBT of the simulated curve"
                },
                total,
                Style::Line,
            ));
            if mixed {
                chart = chart
                    .with(Series::new(
                        "simulated curve, G_I",
                        grown().map(|(a, s)| (a, s.g_i)).collect(),
                        Style::Dashed,
                    ))
                    .with(Series::new(
                        "simulated curve, G_II",
                        grown().map(|(a, s)| (a, s.g_ii)).collect(),
                        Style::Dashed,
                    ));
            }
            chart.save(&dir.join("r_curve.png"), (900, 600))?;
        }
        let mixed = curve.points.iter().any(|p| p.dissipated_by_mode_nmm[1] > 0.0);
        if mixed {
            write_mixity_figures(dir, sim, &growing)?;
        }
    }
    Ok(())
}

/// Figs. 16–17 analogues of a mixed-mode curve (`growing`: the steps where the crack grew).
fn write_mixity_figures(dir: &Path, sim: &Simulation<'_>, growing: &[&CurvePoint]) -> Result<(), ReportError> {
    let curve = sim.curve;
    let cbt: Vec<(f64, StepMixity)> = match sim.mixity {
        Some(m) => curve
            .points
            .iter()
            .zip(&m.steps)
            .filter(|(p, _)| p.crack_length_mm > curve.points[0].crack_length_mm)
            .map(|(p, s)| (p.crack_length_mm, *s))
            .collect(),
        None => Vec::new(),
    };
    let windows = curve.growth_energies(sim.width_mm, GROWTH_WINDOW_MM);
    let mut locus = Vec::new();
    sim.locus.curve_into(&mut locus, 91);
    Chart::new(
        "Fig. 16 analogue: total fracture energy against mode mixity",
        "mode mixity Ψ [°]",
        "G_total = G_I + G_II [N/mm]",
    )
    .with(Series::new("Eq. 6.1 (A.14)", locus, Style::Line))
    .with(Series::new(
        "CBT of the simulated curve (Eqs. 3.2–3.4)",
        cbt.iter().map(|(_, s)| (s.psi_deg, s.g_i + s.g_ii)).collect(),
        Style::Markers,
    ))
    .with(Series::new(
        "crack-tip point: energy dissipated to failure",
        growing
            .iter()
            .map(|p| (tip_mixity_deg(p), p.tip_dissipated_n_per_mm.iter().sum()))
            .collect(),
        Style::Markers,
    ))
    .save(&dir.join("g_total_vs_psi.png"), (900, 600))?;
    let psi = Chart::new(
        "Fig. 17 analogue: mode mixity and T-stress against crack length",
        "crack length from the load line [mm]",
        "Ψ [°]",
    )
    .with(Series::new(
        "Ψ, CBT (Eq. 3.4)",
        cbt.iter().map(|(a, s)| (*a, s.psi_deg)).collect(),
        Style::Line,
    ))
    .with(Series::new(
        "Ψ of the crack-tip point's dissipated energy",
        growing.iter().map(|p| (p.crack_length_mm, tip_mixity_deg(p))).collect(),
        Style::Markers,
    ))
    .with(Series::new(
        format!("Ψ of the cohesive energy release rate ({GROWTH_WINDOW_MM} mm windows)"),
        windows
            .iter()
            .map(|w| (w.crack_mm, mixity_deg(w.g_i, w.g_ii)))
            .collect(),
        Style::LineMarkers,
    ));
    let t: Vec<(f64, f64)> = growing
        .iter()
        .filter(|p| p.t_stress_mpa.is_finite())
        .map(|p| (p.crack_length_mm, p.t_stress_mpa))
        .collect();
    let mut panels = vec![psi];
    if t.len() >= 2 {
        panels.push(
            Chart::new("", "crack length from the load line [mm]", "T-stress σ₁₁ [MPa]").with(Series::new(
                "σ₁₁ 0.01 mm ahead of the tip",
                t,
                Style::Line,
            )),
        );
    }
    save_panels(
        &panels,
        &dir.join("mixity_vs_crack.png"),
        (900, 450 * panels.len() as u32),
    )?;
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
        Abscissa::Opening,
        &curves,
        Some(("independent FE reference", reference)),
    );
    for r in runs {
        let mut s = String::from("displacement_mm,load_N\n");
        for p in &r.curve.points {
            s.push_str(&format!("{:e},{:e}\n", p.opening_mm, p.load_n));
        }
        write_file(dir, &format!("curve_{}.csv", r.name), &s)?;
    }
    write_file(dir, "summary.json", &json)?;
    chart.save(&dir.join("fig6.png"), (900, 600))?;
    Ok(())
}
