//! CLI of the forward model: `simulate`, `verify cohesive`, `verify pirondi`, `bench forward`.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;

use czm_fit::analysis::{curve_mixity, MixitySummary};
use czm_fit::bench::{named_ladders, relate_to_finest, run_ladder, scaling_exponent, Family, LadderRun, Level};
use czm_fit::cohesive::BilinearLaw;
use czm_fit::io::{apply_fitted_params, read_dcb_config, read_load_curve};
use czm_fit::par::Par;
use czm_fit::reduction::Locus;
use czm_fit::report::{
    write_cohesive_patch, write_ladders, write_pirondi, write_simulation, Simulation, SimulationSummary,
};
use czm_fit::solver::{relative_load_misfit, run};
use czm_fit::specimen::DcbConfig;

/// Arguments of `czm-fit simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// DCB case (TOML), e.g. configs/paper_mode1_a50.toml.
    #[arg(long)]
    config: PathBuf,
    /// Override τ_cr [MPa].
    #[arg(long)]
    tau: Option<f64>,
    /// Override K₀ [N/mm³].
    #[arg(long)]
    k0: Option<f64>,
    /// Override G_Ic [N/mm].
    #[arg(long)]
    gic: Option<f64>,
    /// Cohesive parameters from a fit: fit.json of `czm-fit --exp` (mode I) or fit_mode2.json
    /// of `fit-mode2` (mode II); may be given twice. Applied before --tau/--k0/--gic.
    #[arg(long)]
    params: Vec<PathBuf>,
    /// Reference curve (displacement_mm, load_N) drawn dashed in the plot, with E_f reported.
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Compute the T-stress along the curve (reconstructs the bulk at every step).
    #[arg(long)]
    t_stress: bool,
    /// Output folder.
    #[arg(long, default_value = "results/simulate")]
    out: PathBuf,
}

/// `czm-fit simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<()> {
    let mut cfg = read_dcb_config(&args.config)?;
    let mut params_from = Vec::new();
    for p in &args.params {
        params_from.push(apply_fitted_params(p, &mut cfg.cohesive)?);
        println!("{}", params_from[params_from.len() - 1]);
    }
    if let Some(t) = args.tau {
        cfg.cohesive.tau_mpa = t;
    }
    if let Some(k) = args.k0 {
        cfg.cohesive.k0_n_per_mm3 = k;
    }
    if let Some(g) = args.gic {
        cfg.cohesive.g_ic_n_per_mm = g;
    }
    cfg.loading.t_stress |= args.t_stress;
    cfg.validate().context("after the command-line overrides")?;
    let reference = args.reference.as_deref().map(read_load_curve).transpose()?;
    let law = BilinearLaw::new(cfg.cohesive_params())?;
    let t0 = Instant::now();
    let model = cfg.build(Par::default())?;
    let seconds_setup = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let curve = run(&model, &law, &cfg.loading)?;
    let seconds_run = t1.elapsed().as_secs_f64();
    let peak = curve.peak().context("empty curve")?;
    let mixity = curve_mixity(&curve, &cfg.cbt_beam()?, cfg.specimen.crack_correction_mm);
    let params = law.params();
    let locus = Locus::new(params.g_ic, params.g_iic)?;
    let mixity_summary = MixitySummary::new(&curve, &mixity, &params, cfg.specimen.width_mm);
    let summary = SimulationSummary {
        config: args.config.display().to_string(),
        tau_mpa: cfg.cohesive.tau_mpa,
        k0_n_per_mm3: cfg.cohesive.k0_n_per_mm3,
        g_ic_n_per_mm: cfg.cohesive.g_ic_n_per_mm,
        cohesive: params,
        params_from,
        peak_load_n: peak.load_n,
        opening_at_peak_mm: peak.opening_mm,
        final_crack_length_mm: curve.points.last().map_or(f64::NAN, |p| p.crack_length_mm),
        energy_balance_error: curve.energy_balance_error(),
        setup: model.stats(),
        conditioning_warning: model.stats().conditioning_warning(),
        run: curve.stats,
        seconds_setup,
        seconds_run,
        mixity: mixity_summary,
    };
    let named = reference.as_deref().map(|r| ("reference", r));
    let sim = Simulation {
        summary: &summary,
        curve: &curve,
        mixity: mixity.as_ref().ok(),
        locus: &locus,
        width_mm: cfg.specimen.width_mm,
    };
    write_simulation(&args.out, &sim, named)?;
    println!(
        "peak {:.2} N at opening {:.4} mm (δ₁ {:.4} mm); {} particles, {} dofs, {} interface unknowns; setup {:.2} s, run {:.2} s ({} steps, {} Newton iterations); energy balance {:.2e}",
        peak.load_n,
        peak.opening_mm,
        peak.delta1_mm,
        summary.setup.n_particles,
        summary.setup.n_dofs,
        summary.setup.n_interface,
        seconds_setup,
        seconds_run,
        curve.stats.steps,
        curve.stats.newton_iterations,
        summary.energy_balance_error
    );
    println!(
        "conditioning: moment matrices ≤ {:.2e}, global system κ₁ ≈ {:.2e}; process zone {:.2} mm over {} separation nodes",
        summary.setup.moment_condition_max,
        summary.setup.system_condition_estimate,
        curve.stats.process_zone.length_mm,
        curve.stats.process_zone.nodes
    );
    if let Some(w) = &summary.conditioning_warning {
        eprintln!("warning: {w}");
    }
    if let Some(r) = &reference {
        let p_ref = r.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        println!(
            "against the reference: peak {:+.3} %, E_f {:.4}",
            100.0 * (peak.load_n / p_ref - 1.0),
            relative_load_misfit(r, &curve, 100).unwrap_or(f64::NAN)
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
    println!("wrote {}", args.out.display());
    Ok(())
}

/// Arguments of `czm-fit verify cohesive`.
#[derive(Args, Debug)]
pub struct CohesiveArgs {
    /// Output folder.
    #[arg(long, default_value = "results/cohesive_patch")]
    out: PathBuf,
}

/// `czm-fit verify cohesive`.
pub fn verify_cohesive(args: &CohesiveArgs) -> Result<()> {
    let m1 = czm_fit::verify::run_cohesive_patch(1, 240, Par::default())?;
    let m2 = czm_fit::verify::run_cohesive_patch(2, 240, Par::default())?;
    write_cohesive_patch(&args.out, &m1, &m2)?;
    println!(
        "cohesive patch test: max rel error mode I {:.3e}, mode II {:.3e} (of τ_cr)",
        m1.max_rel_error, m2.max_rel_error
    );
    println!("wrote {}", args.out.display());
    Ok(())
}

/// Arguments of `czm-fit verify pirondi`.
#[derive(Args, Debug)]
pub struct PirondiArgs {
    /// The case.
    #[arg(long, default_value = "configs/pirondi.toml")]
    config: PathBuf,
    /// Independent reference curve.
    #[arg(long, default_value = "experiments/pirondi_reference.csv")]
    reference: PathBuf,
    /// Distributions dx:dy:dxc, comma separated (default: 1:1:0.1,0.5:1:0.05; the paper's
    /// third, 0.5:1:0.01, needs a process zone of about 4000 interface unknowns, see README).
    #[arg(long, value_delimiter = ',', value_parser = parse_spacing)]
    distributions: Vec<[f64; 3]>,
    /// Output folder.
    #[arg(long, default_value = "results/pirondi")]
    out: PathBuf,
}

fn parse_spacing(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(':')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}': expected dx:dy:dxc in mm"))?;
    match v.as_slice() {
        [a, b, c] if *a > 0.0 && *b > 0.0 && *c > 0.0 => Ok([*a, *b, *c]),
        _ => Err(format!("'{s}': expected three positive spacings dx:dy:dxc in mm")),
    }
}

/// `czm-fit verify pirondi`.
pub fn verify_pirondi(args: &PirondiArgs, quiet: bool) -> Result<()> {
    let cfg = read_dcb_config(&args.config)?;
    let reference = read_load_curve(&args.reference)?;
    let p_ref = reference.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let spacings = if args.distributions.is_empty() {
        czm_fit::verify::PIRONDI_DISTRIBUTIONS[..2].to_vec()
    } else {
        args.distributions.clone()
    };
    let bar = crate::progress(quiet, spacings.len(), "distributions");
    let runs = czm_fit::verify::run_distributions(&cfg, &spacings, &reference, Par::default(), &|| bar.inc(1))?;
    bar.finish_and_clear();
    write_pirondi(&args.out, &runs, &reference, p_ref)?;
    println!(
        "reference peak {:.2} N ({:.3} N/mm)",
        p_ref,
        p_ref / cfg.specimen.width_mm
    );
    println!(
        "{:>4} {:>16} {:>10} {:>9} {:>9} {:>8} {:>8} {:>8}",
        "name", "dx, dy, dxc", "peak [N]", "peak/B", "err [%]", "E_f", "energy", "time [s]"
    );
    for r in &runs {
        println!(
            "{:>4} {:>16} {:>10.2} {:>9.3} {:>+9.3} {:>8.4} {:>8.1e} {:>8.2}",
            r.name,
            format!("{}, {}, {}", r.spacing[0], r.spacing[1], r.spacing[2]),
            r.peak_load_n,
            r.peak_load_n_per_mm,
            100.0 * r.rel_err_peak_vs_reference,
            r.e_f_vs_reference,
            r.energy_balance_error,
            r.seconds
        );
    }
    println!("wrote {}", args.out.display());
    Ok(())
}

/// Arguments of `czm-fit bench forward`.
#[derive(Args, Debug)]
pub struct BenchForwardArgs {
    /// The cases.
    #[arg(long, value_delimiter = ',', default_values = ["configs/paper_mode1_a50.toml", "configs/pirondi.toml"])]
    configs: Vec<PathBuf>,
    /// Their independent reference curves, in the same order.
    #[arg(
        long,
        value_delimiter = ',',
        default_values = ["experiments/paper_mode1_a50_reference.csv", "experiments/pirondi_reference.csv"]
    )]
    references: Vec<PathBuf>,
    /// Ladders to run: graded, uniform, beam.
    #[arg(long, value_delimiter = ',', default_values = ["graded", "uniform", "beam"], value_parser = ["graded", "uniform", "beam"])]
    families: Vec<String>,
    /// Output folder (forward.csv, forward.png).
    #[arg(long, default_value = "results/bench")]
    out: PathBuf,
}

/// Prints a ladder as a table.
fn print_ladder(case: &str, runs: &[LadderRun]) {
    println!("{case}");
    println!(
        "{:>22} {:>9} {:>6} {:>6} {:>8} {:>7} {:>8} {:>6} {:>7} {:>10} {:>8} {:>10} {:>8} {:>8}",
        "dx,dy,dx_path,dxc",
        "particles",
        "dofs",
        "n_int",
        "setup[s]",
        "run[s]",
        "2nd[s]",
        "steps",
        "newton",
        "peak err*",
        "E_f*",
        "peak err^",
        "E_f^",
        "energy"
    );
    let pct = |v: f64| {
        if v.is_nan() {
            "—".to_string()
        } else {
            format!("{:+.3}%", 100.0 * v)
        }
    };
    let num = |v: f64, digits: usize| {
        if v.is_nan() {
            "—".to_string()
        } else {
            format!("{v:.digits$}")
        }
    };
    for r in runs {
        println!(
            "{:>22} {:>9} {:>6} {:>6} {:>8.2} {:>7.2} {:>8} {:>6} {:>7} {:>10} {:>8} {:>10} {:>8} {:>8.1e}",
            r.level.label(),
            r.setup.n_particles,
            r.setup.n_dofs,
            r.setup.n_interface,
            r.seconds_setup,
            r.seconds_run,
            num(r.seconds_second_run, 2),
            r.stats.steps,
            r.stats.newton_iterations,
            pct(r.peak_error_vs_finest),
            num(r.e_f_vs_finest, 4),
            pct(r.peak_error_vs_reference),
            num(r.e_f_vs_reference, 4),
            r.energy_balance_error
        );
    }
}

/// The law of `base` with every strength × 1.2 and stiffness × 0.8: a second design point.
fn other_law(base: &DcbConfig) -> Result<BilinearLaw> {
    let mut p = base.cohesive_params();
    p.tau_i *= 1.2;
    p.tau_ii *= 1.2;
    p.k0_i *= 0.8;
    p.k0_ii *= 0.8;
    Ok(BilinearLaw::new(p)?)
}

/// `czm-fit bench forward`: per case, the graded, uniform and beam-model ladders, each level
/// with setup and run times (and a second run with other (τ_cr, K₀) on the same setup), the
/// peak error and E_f against the finest graded run and against the reference; the scaling
/// exponents of setup and run over the uniform ladder.
pub fn bench_forward(args: &BenchForwardArgs, quiet: bool) -> Result<()> {
    anyhow::ensure!(
        args.configs.len() == args.references.len(),
        "--configs and --references: one reference per case ({} cases, {} references)",
        args.configs.len(),
        args.references.len()
    );
    let families = named_ladders(&args.families)?;
    let levels: usize = families.iter().map(|f| f.1.len()).sum();
    let bar = crate::progress(quiet, levels * args.configs.len(), "ladder levels");
    let mut cases = Vec::new();
    let mut exponents = Vec::new();
    for (path, reference_path) in args.configs.iter().zip(&args.references) {
        let base = read_dcb_config(path)?;
        let reference = read_load_curve(reference_path)?;
        let law = BilinearLaw::new(base.cohesive_params())?;
        let second = other_law(&base)?;
        let mut ladders = Vec::new();
        for (name, ladder) in &families {
            let runs = run_ladder(&base, ladder, &law, Some(&second), Some(&reference), &|| bar.inc(1))
                .with_context(|| format!("{}, {name} ladder", path.display()))?;
            ladders.push((format!("{} {name}", path.display()), runs));
        }
        let finest = ladders[0].1.last().map(|r| r.curve.clone()).unwrap_or_default();
        for (_, runs) in &mut ladders {
            relate_to_finest(runs, &finest);
        }
        if let Some((_, uniform)) = ladders.iter().find(|l| l.0.ends_with("uniform")) {
            let particles: Vec<f64> = uniform.iter().map(|r| r.setup.n_particles as f64).collect();
            let phase = |f: &dyn Fn(&LadderRun) -> f64| {
                scaling_exponent(&particles, &uniform.iter().map(f).collect::<Vec<_>>()).unwrap_or(f64::NAN)
            };
            exponents.push((
                path.display().to_string(),
                particles.last().unwrap_or(&f64::NAN) / particles.first().unwrap_or(&f64::NAN),
                phase(&|r| r.seconds_setup),
                phase(&|r| r.seconds_run),
                phase(&|r| r.seconds_total()),
            ));
        }
        cases.extend(ladders);
    }
    bar.finish_and_clear();
    for (case, runs) in &cases {
        print_ladder(case, runs);
    }
    println!("* against the case's finest graded run (1, 0.5, 0.5, 0.125); ^ against the independent reference");
    println!("2nd: a run with τ × 1.2 and K₀ × 0.8 on the same setup (parameter setup + stepping only)");
    println!("scaling over the uniform ladder (time ∝ particles^p, least squares in log–log):");
    for (case, factor, setup, run, total) in &exponents {
        println!(
            "  {case}: particles × {factor:.1}: setup p = {setup:.2}, run p = {run:.2}, setup + run p = {total:.2}"
        );
    }
    write_ladders(&args.out, "forward", "Forward model: time against error", &cases)?;
    println!("wrote {}", args.out.join("forward.csv").display());
    Ok(())
}

/// Arguments of `czm-fit bench table5`.
#[derive(Args, Debug)]
pub struct BenchTable5Args {
    /// The cases (default: the three Table 5 cases and pure mode II).
    #[arg(
        long,
        value_delimiter = ',',
        default_values = ["configs/mixed_R-2_a80.toml", "configs/mixed_R-2_a130.toml", "configs/mixed_R-1.3_a80.toml", "configs/mode2_a80.toml"]
    )]
    configs: Vec<PathBuf>,
    /// Output folder (table5.csv, table5.png).
    #[arg(long, default_value = "results/bench")]
    out: PathBuf,
}

/// `czm-fit bench table5`: each mixed-mode case at its config's discretization and two finer
/// ones; time of a curve from scratch against the peak error vs the finest (issue 6: < 10 s
/// at ≤ 1 %).
pub fn bench_table5(args: &BenchTable5Args, quiet: bool) -> Result<()> {
    let mut cases = Vec::new();
    let bar = crate::progress(quiet, 3 * args.configs.len(), "Table 5 cases × levels");
    for path in &args.configs {
        let base = read_dcb_config(path)?;
        let d = base.discretization;
        let own = Level {
            family: Family::Graded,
            adherend: d.adherend,
            crack_path_dx: d.crack_path_dx.unwrap_or(d.adherend[0]),
            cohesive: d.cohesive,
        };
        let finer = Level {
            crack_path_dx: 0.5 * own.crack_path_dx,
            cohesive: 0.5 * own.cohesive,
            ..own
        };
        let finest = Level {
            adherend: [0.5 * own.adherend[0], 0.5 * own.adherend[1]],
            ..finer
        };
        let law = BilinearLaw::new(base.cohesive_params())?;
        let runs = run_ladder(&base, &[own, finer, finest], &law, None, None, &|| bar.inc(1))
            .with_context(|| path.display().to_string())?;
        cases.push((path.display().to_string(), runs));
    }
    bar.finish_and_clear();
    for (case, runs) in &cases {
        print_ladder(case, runs);
    }
    println!("* against the case's finest run (last row)");
    println!("config discretization (first row of each case):");
    for (case, runs) in &cases {
        let r = &runs[0];
        println!(
            "  {case}: {:.2} s from scratch ({:.2} s setup + {:.2} s run), peak {:.2} N, {:+.3} % vs finest",
            r.seconds_total(),
            r.seconds_setup,
            r.seconds_run,
            r.peak_load_n,
            100.0 * r.peak_error_vs_finest
        );
    }
    write_ladders(&args.out, "table5", "Table 5 cases: time against peak error", &cases)?;
    println!("wrote {}", args.out.join("table5.csv").display());
    Ok(())
}
