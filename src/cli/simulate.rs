//! `czm-fit simulate`: the forward run of a DCB case.
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use clap::Args;

use super::common::{
    open_out, print_discretization_estimate, print_receipt, print_warnings, PlausibilityArgs, RecordArgs,
};
use super::fit::ModelArg;
use czm_fit::report::OutputFolder;
use czm_fit::report::{write_partial_curve, write_simulation, Simulation};
use czm_fit::solver::Abscissa;
use czm_fit::workflow::{self, SimulateJob, SimulationRun, WorkflowError};

/// Arguments of `czm-fit simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// DCB case (TOML), e.g. configs/paper_mode1_a50.toml.
    #[arg(long)]
    config: PathBuf,
    /// Override τ_cr \[MPa\].
    #[arg(long, allow_hyphen_values = true)]
    tau: Option<f64>,
    /// Override K₀ \[N/mm³\].
    #[arg(long, allow_hyphen_values = true)]
    k0: Option<f64>,
    /// Override G_Ic \[N/mm\].
    #[arg(long, allow_hyphen_values = true)]
    gic: Option<f64>,
    /// Cohesive parameters from a fit: fit.json of `czm-fit --exp` (mode I; a fit that names
    /// its law family, bilinear or trilinear, replaces the config's law) or fit_mode2.json of
    /// `fit-mode2` (mode II); may be given twice. Applied before --tau/--k0/--gic.
    #[arg(long)]
    params: Vec<PathBuf>,
    /// Reference curve (displacement_mm, load_N, or as --columns maps it) drawn dashed in
    /// the plot; the peak error and E_f go to summary.json (`reference`): the prediction of
    /// a specimen the law was not fitted to.
    #[arg(long)]
    reference: Option<PathBuf>,
    /// How the reference is read and cleaned.
    #[command(flatten)]
    record: RecordArgs,
    #[command(flatten)]
    plausibility: PlausibilityArgs,
    /// Compute the T-stress along the curve (reconstructs the bulk at every step).
    #[arg(long)]
    t_stress: bool,
    /// Relative peak-load error to choose the spacings for (e.g. 1e-3), replacing the
    /// config's; the run is then checked on spacings × 1.5 (as with the config's
    /// `discretization.tolerance`). Allowed: 1e-5 to 0.05.
    #[arg(long)]
    tolerance: Option<f64>,
    /// Forward model: the SSPH/MLPG DCB, or the beam model of the fits (`--model beam` on a
    /// fit of `--model beam`: the law on the model it was fitted with; mode I only).
    #[arg(long, value_enum, default_value = "ssph")]
    model: ModelArg,
    /// The prediction band: the load's 95 % interval at every opening, propagated linearly
    /// from the covariance of the last --params fit.json with an uncertainty (one run with
    /// the sensitivities), from --modulus-sd (two more runs) and from the scatter of
    /// --replicates (one run each); `band.csv`, drawn in curve.png, `band` in summary.json
    /// with the fraction of the reference inside it. Without replicates the scatter between
    /// specimens in anything else (a₀ datum, R-curve) is not in it.
    #[arg(long)]
    band: bool,
    /// Relative standard deviation of the arm modulus for --band (E₁, E₂, G₁₂ together), e.g.
    /// 0.067 for the spread of a series' calibrations; 0 < σ_E ≤ 0.5.
    #[arg(long, requires = "band")]
    modulus_sd: Option<f64>,
    /// Fits of single specimens of the series for --band (fit.json each, two or more, e.g. the
    /// per-record fits of a series), each run on this config with its own law and arm modulus:
    /// the band becomes a prediction interval for another specimen (Student's t of their
    /// scatter; 12.7 × their sd for two, 4.3 × for three).
    #[arg(long, requires = "band", num_args = 1.., value_name = "FIT")]
    replicates: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results/simulate")]
    out: PathBuf,
}

/// `czm-fit simulate`. A run that stops early writes its converged part to
/// `partial_curve.csv`, and nothing else.
pub fn simulate(args: &SimulateArgs) -> Result<()> {
    let job = SimulateJob {
        config: args.config.clone(),
        tau: args.tau,
        k0: args.k0,
        gic: args.gic,
        params: args.params.clone(),
        reference: args.reference.clone(),
        format: args.record.format(),
        cleaning: args.record.cleaning(),
        t_stress: args.t_stress,
        skip_plausibility: args.plausibility.skip_plausibility,
        tolerance: args.tolerance,
        model: args.model.into(),
        band: args.band,
        modulus_sd: args.modulus_sd,
        replicates: args.replicates.clone(),
    };
    let inputs: Vec<&Path> = std::iter::once(args.config.as_path())
        .chain(args.params.iter().map(PathBuf::as_path))
        .chain(args.replicates.iter().map(PathBuf::as_path))
        .chain(args.reference.as_deref())
        .collect();
    let folder = open_out(&args.out, "simulate", &inputs)?;
    let sim = match workflow::simulate(&job) {
        Ok(sim) => sim,
        Err(e) => return Err(stopped_early(e, folder)),
    };
    let sim_files = Simulation {
        summary: &sim.summary,
        curve: &sim.curve,
        mixity: sim.mixity.as_ref().ok(),
        locus: &sim.locus,
        width_mm: sim.config.specimen.width_mm,
        law_curve: &sim.law_curve,
        shear_law_curve: sim.shear_law_curve.as_deref(),
        reference_r_curve: sim.reference_r_curve.as_deref(),
        band: sim.band.as_ref(),
        replicate_curves: &sim.replicate_curves,
    };
    write_simulation(
        folder.path(),
        &sim_files,
        sim.reference.as_deref().map(|r| ("reference", r)),
    )?;
    folder.commit()?;
    print_summary(&sim);
    println!("wrote {}", args.out.display());
    Ok(())
}

/// The error of a failed run; when the run stopped early, its converged part is the
/// folder's new content, `out/partial_curve.csv`, and the message names the file (every
/// other failure leaves `out` as it was).
fn stopped_early(e: WorkflowError, folder: OutputFolder) -> anyhow::Error {
    let Some(partial) = e.partial_curve() else {
        return e.into();
    };
    let last = partial.points.last().map_or(0.0, |p| p.opening_mm);
    let written = write_partial_curve(folder.path(), partial).map(|p| folder.shown(&p));
    match written
        .map_err(anyhow::Error::from)
        .and_then(|p| Ok(folder.commit().map(|()| p)?))
    {
        Ok(path) => anyhow!(
            "{e}\nthe {} converged steps (to opening {last:.6} mm) are in {}",
            partial.stats.steps,
            path.display()
        ),
        Err(w) => anyhow!("{e}\n(the converged part could not be written: {w})"),
    }
}

/// The log of a run: parameters applied, peak, sizes, timings, conditioning, reference,
/// mode mixity.
fn print_summary(sim: &SimulationRun) {
    let (summary, curve, peak) = (&sim.summary, &sim.curve, &sim.peak);
    for applied in &summary.params_from {
        println!("{applied}");
    }
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    if summary.law != "bilinear" {
        let shown: Vec<String> = summary.law_parameters.iter().map(|(n, v)| format!("{n} {v}")).collect();
        println!("{} law: {}", summary.law, shown.join(", "));
    }
    let sizes = summary.setup.as_ref().map_or("beam model".to_string(), |s| {
        format!(
            "{} particles, {} dofs, {} interface unknowns",
            s.n_particles, s.n_dofs, s.n_interface
        )
    });
    println!(
        "peak {:.2} N at opening {:.4} mm (δ₁ {:.4} mm); {sizes}; setup {:.2} s, run {:.2} s ({} steps, {} Newton iterations); energy balance {:.2e}",
        peak.load_n,
        peak.opening_mm,
        peak.delta1_mm,
        summary.seconds_setup,
        summary.seconds_run,
        curve.stats.steps,
        curve.stats.newton_iterations,
        summary.energy_balance_error
    );
    if let Some(setup) = &summary.setup {
        println!(
            "conditioning: moment matrices ≤ {:.2e}, global system κ₁ ≈ {:.2e}; process zone {:.2} mm over {} separation nodes",
            setup.moment_condition_max,
            setup.system_condition_estimate,
            curve.stats.process_zone.length_mm,
            curve.stats.process_zone.nodes
        );
    }
    if let Some(w) = &summary.conditioning_warning {
        eprintln!("warning: {w}");
    }
    if let Some(check) = &summary.discretization_check {
        let d = &summary.discretization;
        println!(
            "spacings: adherend ({:.3}, {:.3}) mm, cohesive {:.3} mm{}",
            d.adherend[0],
            d.adherend[1],
            d.cohesive,
            if d.spacing_from_tolerance {
                ", chosen from the tolerance"
            } else {
                ""
            }
        );
        print_discretization_estimate(check);
        print_warnings(check.warning.as_slice());
    }
    if let Some(receipt) = &summary.record_cleaning {
        print_receipt(receipt);
    }
    if let Some(check) = &summary.plausibility {
        print_warnings(&check.warnings);
    }
    if let Some(w) = &summary.large_opening.warning {
        eprintln!("warning: {w}");
    }
    if let Some(r) = &sim.against_reference {
        println!(
            "against the reference: peak {:+.3} %, E_f {:.4} over {} {:.3}–{:.3} mm",
            100.0 * r.peak_difference,
            r.e_f,
            match summary.abscissa {
                Abscissa::Opening => "openings",
                Abscissa::TopArm => "the top arm's δ₁",
            },
            r.compared_mm[0],
            r.compared_mm[1]
        );
        if let Some(c) = &r.r_curve {
            println!(
                "R-curves (reduce's rule): initiation G {:.3} N/mm (record {:.3}), plateau {:.3} N/mm (record {:.3}) from a − a₀ = {:.1} mm (record {:.1} mm)",
                c.simulated.initiation_g_n_per_mm,
                c.record.initiation_g_n_per_mm,
                c.simulated.plateau_g_n_per_mm,
                c.record.plateau_g_n_per_mm,
                c.simulated.plateau_start_extension_mm,
                c.record.plateau_start_extension_mm
            );
        }
    }
    if let Some(b) = &summary.band {
        let sources: Vec<String> = (b.covariance_from.as_ref())
            .map(|f| format!("the covariance of {} in {f}", b.parameters.join(", ")))
            .into_iter()
            .chain(b.modulus_sd.map(|s| format!("the arm modulus ± {:.1} %", 100.0 * s)))
            .chain(b.replicates.as_ref().map(|r| {
                let peaks: Vec<String> = r.peak_n.iter().map(|p| format!("{p:.1}")).collect();
                format!(
                    "the scatter of {} replicates (peaks {} N, × {:.2} at the peak)",
                    r.fits.len(),
                    peaks.join(", "),
                    b.peak_factor_95
                )
            }))
            .collect();
        for (fit, why) in (b.replicates.iter()).flat_map(|r| r.fits.iter().zip(&r.stopped_why)) {
            if let Some(why) = why {
                println!("warning: replicate {fit} stopped early, the band ends there: {why}");
            }
        }
        println!(
            "95 % band from {}: peak {:.2} N {}{}",
            sources.join(" and "),
            b.peak_n,
            match b.peak_95_n {
                [lo, hi] if lo.is_finite() && hi.is_finite() => format!("[{lo:.2}, {hi:.2}]"),
                _ => "[its interval unknown: a replicate stopped before its peak]".to_string(),
            },
            match (b.reference_inside, b.reference_samples) {
                (Some(f), Some(n)) => format!("; the reference inside it at {:.0} % of its {n} samples", 100.0 * f),
                _ => String::new(),
            }
        );
    }
    let m = &summary.mixity;
    match (&m.note, m.delta_source) {
        (None, Some(source)) => println!(
            "CBT mode mixity (Δ {:.2} mm, {source:?}): Ψ {:.1}°–{:.1}° while the crack grows; |Ψ_CBT − Ψ_rate| mean {:.2}°, max {:.2}°; |Ψ_CBT − Ψ_tip| mean {:.2}°, max {:.2}°",
            m.delta_mm,
            m.psi_range_deg[0],
            m.psi_range_deg[1],
            m.psi_rate_difference_deg[0],
            m.psi_rate_difference_deg[1],
            m.psi_tip_difference_deg[0],
            m.psi_tip_difference_deg[1],
        ),
        (note, _) => println!("{}", note.as_deref().unwrap_or("no CBT mode mixity")),
    }
    if m.max_a14_deviation.is_finite() {
        println!(
            "crack-tip energy against A.14: |D_I/G_Ic + D_II/G_IIc − 1| ≤ {:.2e}",
            m.max_a14_deviation
        );
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    #[test]
    fn negative_overrides_parse_and_are_left_to_the_config_check() {
        let cli = Cli::try_parse_from([
            "czm-fit", "simulate", "--config", "c.toml", "--tau", "-3", "--gic", "-1e-3",
        ])
        .unwrap();
        let Some(Command::Simulate(a)) = cli.command else {
            panic!("not simulate");
        };
        assert_eq!((a.tau, a.gic), (Some(-3.0), Some(-1e-3)));
    }
}
