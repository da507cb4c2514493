//! CLI of the benchmarks `bench stress`, `bench fit` and `bench sweep`.
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use czm_fit::bench::identification::{relate_identification, run_identification_ladder};
use czm_fit::bench::named_ladders;
use czm_fit::bench::stress::{run_case, stress_cases, Expectation};
use czm_fit::cohesive::BilinearLaw;
use czm_fit::doe::{FitOptions, Region, TargetCurve};
use czm_fit::io::{read_dcb_config, read_load_curve};
use czm_fit::par::Par;
use czm_fit::report::{write_identification, write_stress};
use czm_fit::solver::run;

/// Arguments of `czm-fit bench stress`.
#[derive(Args, Debug)]
pub struct BenchStressArgs {
    /// The case every stress test perturbs.
    #[arg(long, default_value = "configs/paper_mode1_a50.toml")]
    config: PathBuf,
    /// Skip the slow cases (those compared with a finest-level run).
    #[arg(long)]
    fast: bool,
    /// Only the cases of these names (jitter, K0, tau, steps, penalty, support, a0, dxc).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Output folder (stress.csv, stress.json).
    #[arg(long, default_value = "results/bench")]
    out: PathBuf,
}

/// `czm-fit bench stress`: every stress case, its outcome against its expectation, a table.
pub fn bench_stress(args: &BenchStressArgs, quiet: bool) -> Result<()> {
    let base = read_dcb_config(&args.config)?;
    let law = BilinearLaw::new(base.cohesive_params())?;
    let base_curve = run(&base.build(Par::default())?, &law, &base.loading).context("the unperturbed run")?;
    let cases: Vec<_> = stress_cases(&base)
        .into_iter()
        .filter(|c| !(args.fast && c.slow()) && (args.only.is_empty() || args.only.iter().any(|n| n == c.name)))
        .collect();
    let bar = crate::progress(quiet, cases.len(), "stress cases");
    let outcomes: Vec<_> = cases
        .iter()
        .map(|c| {
            let o = run_case(c, &base_curve);
            bar.inc(1);
            o
        })
        .collect();
    bar.finish_and_clear();
    println!(
        "{:<8} {:<70} {:>8} {:>10} {:>9} {:>8} {:>8} {:>7}  outcome",
        "case", "what", "ref", "peak [N]", "Δpeak", "E_f", "energy", "t [s]"
    );
    for (c, o) in cases.iter().zip(&outcomes) {
        let expected = match &c.expectation {
            Expectation::Close { peak, e_f } if e_f.is_finite() => {
                format!("|Δpeak| ≤ {:.1} %, E_f ≤ {e_f}", 100.0 * peak)
            }
            Expectation::Close { peak, .. } => format!("|Δpeak| ≤ {:.1} %", 100.0 * peak),
            Expectation::Fails(says) => format!("error naming '{says}'"),
        };
        println!(
            "{:<8} {:<70} {:>8} {:>10.2} {:>+8.3}% {:>8.4} {:>8.1e} {:>7.2}  {} (expected {expected}){}{}",
            o.name,
            o.what,
            format!("{:?}", o.reference),
            o.peak_load_n,
            100.0 * o.peak_difference,
            o.e_f,
            o.energy_balance_error,
            o.seconds,
            if o.passed { "PASS" } else { "FAIL" },
            o.error
                .as_deref()
                .map(|e| format!("\n         error: {e}"))
                .unwrap_or_default(),
            o.warning
                .as_deref()
                .map(|w| format!("\n         warning: {w}"))
                .unwrap_or_default(),
        );
    }
    write_stress(&args.out, &outcomes)?;
    let failed = outcomes.iter().filter(|o| !o.passed).count();
    println!(
        "{} of {} cases as expected; wrote {}",
        outcomes.len() - failed,
        outcomes.len(),
        args.out.join("stress.csv").display()
    );
    Ok(())
}

/// Arguments of `czm-fit bench fit` and `bench sweep`.
#[derive(Args, Debug)]
pub struct BenchFitArgs {
    /// Experimental curve.
    #[arg(long, default_value = "experiments/mode1.csv")]
    exp: PathBuf,
    /// The specimen.
    #[arg(long, default_value = "configs/paper_mode1_a50.toml")]
    config: PathBuf,
    /// λ values (`bench fit`: the first only).
    #[arg(long, value_delimiter = ',')]
    lambdas: Vec<f64>,
    /// Ladders: graded, uniform, beam.
    #[arg(long, value_delimiter = ',', default_values = ["graded", "uniform", "beam"], value_parser = ["graded", "uniform", "beam"])]
    families: Vec<String>,
    /// τ_cr range low,high [MPa] of the first design.
    #[arg(long, value_delimiter = ',', default_values_t = [8.0, 16.0])]
    tau_range: Vec<f64>,
    /// K₀ range low,high [N/mm³] of the first design.
    #[arg(long, value_delimiter = ',', default_values_t = [1500.0, 4500.0])]
    k0_range: Vec<f64>,
    /// Output folder.
    #[arg(long, default_value = "results/bench")]
    out: PathBuf,
}

/// `czm-fit bench fit` (one λ, default 0.5) or `bench sweep` (default λ = 0, 0.5, 1): the
/// identification on every level of the graded, uniform and beam ladders; time against the
/// parameter difference from the finest graded level's fit.
pub fn bench_identification(args: &BenchFitArgs, sweep: bool, quiet: bool) -> Result<()> {
    let name = if sweep { "sweep" } else { "fit" };
    let lambdas = match (sweep, args.lambdas.as_slice()) {
        (false, []) => vec![0.5],
        (false, l) => vec![l[0]],
        (true, []) => vec![0.0, 0.5, 1.0],
        (true, l) => l.to_vec(),
    };
    anyhow::ensure!(
        lambdas.iter().all(|l| (0.0..=1.0).contains(l)),
        "--lambdas: every λ in [0, 1] (got {lambdas:?})"
    );
    anyhow::ensure!(
        args.tau_range.len() == 2 && args.k0_range.len() == 2,
        "--tau-range and --k0-range take low,high"
    );
    let base = read_dcb_config(&args.config)?;
    let exp = TargetCurve::new(read_load_curve(&args.exp)?).with_context(|| args.exp.display().to_string())?;
    let opts = FitOptions::new(Region::new(
        [args.tau_range[0], args.tau_range[1]],
        [args.k0_range[0], args.k0_range[1]],
    )?);
    let families = named_ladders(&args.families)?;
    let total: usize = families.iter().map(|f| f.1.len()).sum();
    let bar = crate::progress(quiet, total, "identifications");
    let mut cases = Vec::new();
    for (family, ladder) in &families {
        let runs = run_identification_ladder(&base, ladder, &exp, &lambdas, &opts, &|| bar.inc(1))
            .with_context(|| format!("{family} ladder"))?;
        cases.push((family.to_string(), runs));
    }
    bar.finish_and_clear();
    let reference = cases[0].1.last().map(|r| r.optima.clone()).unwrap_or_default();
    for (_, runs) in &mut cases {
        relate_identification(runs, &reference)?;
    }
    println!(
        "{} on {} (λ = {:?}); errors against the finest graded level's fit",
        if sweep { "λ sweep" } else { "fit" },
        args.exp.display(),
        lambdas
    );
    println!(
        "{:<8} {:>22} {:>9} {:>8} {:>8} {:>6} {:>5} {:>9} {:>9} {:>8} {:>9} {:>9}",
        "ladder", "level", "size", "setup[s]", "fits[s]", "runs", "λ", "τ [MPa]", "K₀", "E_f", "Δτ/τ*", "ΔK₀/K₀*"
    );
    for (family, runs) in &cases {
        for r in runs {
            for o in &r.optima {
                println!(
                    "{:<8} {:>22} {:>9} {:>8.2} {:>8.2} {:>6} {:>5} {:>9.3} {:>9.0} {:>8.4} {:>+8.2}% {:>+8.2}%",
                    family,
                    r.level.label(),
                    r.size,
                    r.seconds_setup,
                    r.seconds_fit,
                    r.forward_runs,
                    o.lambda,
                    o.tau_cr_mpa,
                    o.k0_n_per_mm3,
                    o.e_f,
                    100.0 * o.tau_error,
                    100.0 * o.k0_error
                );
            }
        }
    }
    let title = if sweep {
        "λ sweep: time against parameter error"
    } else {
        "Fit: time against parameter error"
    };
    write_identification(&args.out, name, title, &cases)?;
    println!("wrote {}", args.out.join(format!("{name}.csv")).display());
    Ok(())
}
