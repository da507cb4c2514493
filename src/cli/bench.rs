//! `czm-fit bench …`: run time against error of the MLPG solve, the forward model on
//! discretization ladders, the stress cases, and the identification on every ladder level.
use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;

use super::common::{number_or_dash, open_out, percent_or_dash, with_progress};
use super::verify::MmsArgs;
use czm_fit::bench::stress::Expectation;
use czm_fit::bench::LadderRun;
use czm_fit::report::{write_identification, write_ladders, write_stress};
use czm_fit::workflow::{self, ForwardBenchJob, IdentificationBenchJob, ParamRange};

/// The ladders a bench may run.
const FAMILIES: [&str; 3] = ["graded", "uniform", "beam"];

/// `czm-fit bench mms`: per grid, particles, DOFs and the time of each phase, and the error.
pub fn mms(args: &MmsArgs, quiet: bool) -> Result<()> {
    let (study, _) = with_progress(quiet, |p| workflow::verify_mms(&args.job(), p))?;
    println!(
        "{:>9} {:>9} {:>7} {:>9} {:>10} {:>10} {:>10} {:>9} {:>9} {:>8} {:>8} {:>10}",
        "grid",
        "particles",
        "dofs",
        "nnz",
        "neighb[s]",
        "basis[cpu]",
        "assemb[s]",
        "order[s]",
        "numeric[s]",
        "solve[s]",
        "total[s]",
        "err_u"
    );
    for l in &study.levels {
        let a = &l.assembly;
        println!(
            "{:>9} {:>9} {:>7} {:>9} {:>10.4} {:>10.3} {:>10.3} {:>9.3} {:>9.3} {:>8.4} {:>8.3} {:>10.3e}",
            format!("{}x{}", l.nx, l.ny),
            a.n_particles,
            a.n_dofs,
            a.nnz,
            a.seconds_neighbours,
            a.cpu_seconds_basis,
            a.seconds_assembly,
            l.solve.seconds_symbolic,
            l.solve.seconds_numeric,
            l.solve.seconds_solve,
            l.seconds,
            l.errors.err_u_l2
        );
    }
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
    #[arg(long, value_delimiter = ',', default_values = FAMILIES, value_parser = FAMILIES)]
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
    for r in runs {
        println!(
            "{:>22} {:>9} {:>6} {:>6} {:>8.2} {:>7.2} {:>8} {:>6} {:>7} {:>10} {:>8} {:>10} {:>8} {:>8.1e}",
            r.level.label(),
            r.setup.n_particles,
            r.setup.n_dofs,
            r.setup.n_interface,
            r.seconds_setup,
            r.seconds_run,
            number_or_dash(r.seconds_second_run, 2),
            r.stats.steps,
            r.stats.newton_iterations,
            percent_or_dash(r.peak_error_vs_finest),
            number_or_dash(r.e_f_vs_finest, 4),
            percent_or_dash(r.peak_error_vs_reference),
            number_or_dash(r.e_f_vs_reference, 4),
            r.energy_balance_error
        );
    }
}

/// `czm-fit bench forward`.
pub fn forward(args: &BenchForwardArgs, quiet: bool) -> Result<()> {
    let job = ForwardBenchJob {
        configs: args.configs.clone(),
        references: args.references.clone(),
        families: args.families.clone(),
    };
    let inputs: Vec<&Path> = args
        .configs
        .iter()
        .chain(&args.references)
        .map(PathBuf::as_path)
        .collect();
    let folder = open_out(&args.out, "bench forward", &inputs)?;
    let bench = with_progress(quiet, |p| workflow::bench_forward(&job, p))?;
    for (case, runs) in &bench.ladders {
        print_ladder(case, runs);
    }
    println!("* against the case's finest graded run (0.5, 0.5, 0.5, 0.125); ^ against the independent reference");
    for (case, front) in bench.default_on_front() {
        match front {
            Ok(run) => println!(
                "{case}: the shipped default {} is on the time–error front",
                run.level.label()
            ),
            Err((run, by)) => println!(
                "{case}: the shipped default {} is dominated by {}",
                run.level.label(),
                by.iter().map(|r| r.level.label()).collect::<Vec<_>>().join("; ")
            ),
        }
    }
    println!("2nd: a run with τ × 1.2 and K₀ × 0.8 on the same setup (parameter setup + stepping only)");
    println!("scaling over the uniform ladder (time ∝ particles^p, least squares in log–log):");
    for s in &bench.scaling {
        println!(
            "  {}: particles × {:.1}: setup p = {:.2}, run p = {:.2}, setup + run p = {:.2}",
            s.case, s.particle_factor, s.setup, s.run, s.total
        );
    }
    write_ladders(
        folder.path(),
        "forward",
        "Forward model: time against error",
        &bench.ladders,
    )?;
    folder.commit()?;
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

/// `czm-fit bench table5`.
pub fn table5(args: &BenchTable5Args, quiet: bool) -> Result<()> {
    let inputs: Vec<&Path> = args.configs.iter().map(PathBuf::as_path).collect();
    let folder = open_out(&args.out, "bench table5", &inputs)?;
    let cases = with_progress(quiet, |p| workflow::bench_table5(&args.configs, p))?;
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
    write_ladders(
        folder.path(),
        "table5",
        "Table 5 cases: time against peak error",
        &cases,
    )?;
    folder.commit()?;
    println!("wrote {}", args.out.join("table5.csv").display());
    Ok(())
}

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

/// `czm-fit bench stress`: every case's outcome against its expectation, as a table.
pub fn stress(args: &BenchStressArgs, quiet: bool) -> Result<()> {
    let folder = open_out(&args.out, "bench stress", &[&args.config])?;
    let cases = with_progress(quiet, |p| {
        workflow::bench_stress(&args.config, args.fast, &args.only, p)
    })?;
    println!(
        "{:<8} {:<70} {:>8} {:>10} {:>9} {:>8} {:>8} {:>7}  outcome",
        "case", "what", "ref", "peak [N]", "Δpeak", "E_f", "energy", "t [s]"
    );
    for (c, o) in &cases {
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
    let outcomes: Vec<_> = cases.into_iter().map(|(_, o)| o).collect();
    write_stress(folder.path(), &outcomes)?;
    folder.commit()?;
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
    /// λ values (`bench fit`: one, default 0.5; `bench sweep`: default 0, 0.5, 1; none repeated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    lambdas: Vec<f64>,
    /// Ladders: graded, uniform, beam.
    #[arg(long, value_delimiter = ',', default_values = FAMILIES, value_parser = FAMILIES)]
    families: Vec<String>,
    /// τ_cr range low,high \[MPa\] of the first design.
    #[arg(long, value_name = "LOW,HIGH", default_value = "8,16", allow_hyphen_values = true)]
    tau_range: ParamRange,
    /// K₀ range low,high \[N/mm³\] of the first design.
    #[arg(
        long,
        value_name = "LOW,HIGH",
        default_value = "1500,4500",
        allow_hyphen_values = true
    )]
    k0_range: ParamRange,
    /// Output folder.
    #[arg(long, default_value = "results/bench")]
    out: PathBuf,
}

/// `czm-fit bench fit` (one λ, default 0.5) or `bench sweep` (default λ = 0, 0.5, 1): the
/// identification on every level of the ladders; time against the parameter difference
/// from the finest graded level's fit.
pub fn identification(args: &BenchFitArgs, sweep: bool, quiet: bool) -> Result<()> {
    let lambdas = match (sweep, args.lambdas.as_slice()) {
        (false, []) => vec![czm_fit::doe::DEFAULT_LAMBDA],
        (false, &[l]) => vec![l],
        (false, l) => anyhow::bail!("bench fit --lambdas {l:?}: one λ (bench sweep takes several)"),
        (true, []) => vec![0.0, 0.5, 1.0],
        (true, l) => l.to_vec(),
    };
    let job = IdentificationBenchJob {
        exp: args.exp.clone(),
        config: args.config.clone(),
        lambdas,
        families: args.families.clone(),
        tau_range: args.tau_range,
        k0_range: args.k0_range,
    };
    let (name, title) = if sweep {
        ("sweep", "λ sweep: time against parameter error")
    } else {
        ("fit", "Fit: time against parameter error")
    };
    let folder = open_out(&args.out, &format!("bench {name}"), &[&args.exp, &args.config])?;
    let cases = with_progress(quiet, |p| workflow::bench_identification(&job, p))?;
    println!(
        "{} on {} (λ = {:?}); errors against the finest graded level's fit",
        if sweep { "λ sweep" } else { "fit" },
        args.exp.display(),
        job.lambdas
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
    write_identification(folder.path(), name, title, &cases)?;
    folder.commit()?;
    println!("wrote {}", args.out.join(format!("{name}.csv")).display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::Cli;

    #[test]
    fn bench_ranges_take_two_numbers_like_every_other_command() {
        let parse = |r: &str| Cli::try_parse_from(["czm-fit", "bench", "fit", "--tau-range", r]);
        assert!(parse("2.5,4.5").is_ok());
        for bad in ["2.5", "1,2,3"] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains("two numbers"), "{e}");
        }
        assert!(Cli::try_parse_from(["czm-fit", "bench", "sweep", "--lambdas", "-0.5,1"]).is_ok());
    }
}

/// Arguments of `czm-fit bench uncertainty`.
#[derive(Args, Debug)]
pub struct BenchUncertaintyArgs {
    /// The specimen: its law is the truth, its discretization the fitted model's (the records
    /// come from spacings / 2).
    #[arg(long, default_value = "configs/paper_mode1_a50.toml")]
    config: PathBuf,
    /// Forward model of the records and the fits.
    #[arg(long, value_enum, default_value_t = super::fit::ModelArg::Ssph)]
    model: super::fit::ModelArg,
    /// Relative noise levels σ on the load.
    #[arg(long, value_delimiter = ',', default_values_t = [0.005, 0.015])]
    noise: Vec<f64>,
    /// Records per noise level.
    #[arg(long, default_value_t = 100)]
    records: usize,
    /// λ of the fits.
    #[arg(long, default_value_t = 1.0)]
    lambda: f64,
    /// τ_cr range low,high \[MPa\] of the first design.
    #[arg(long, value_name = "LOW,HIGH", default_value = "8,16", allow_hyphen_values = true)]
    tau_range: ParamRange,
    /// K₀ range low,high \[N/mm³\] of the first design.
    #[arg(
        long,
        value_name = "LOW,HIGH",
        default_value = "1500,4500",
        allow_hyphen_values = true
    )]
    k0_range: ParamRange,
    /// Seed of the first record's noise.
    #[arg(long, default_value_t = 14)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "results/bench/uncertainty")]
    out: PathBuf,
}

/// `czm-fit bench uncertainty`: the coverage of the 95 % intervals on synthetic records of
/// a finer model (`workflow::bench_coverage`).
pub fn uncertainty(args: &BenchUncertaintyArgs, quiet: bool) -> Result<()> {
    let job = workflow::CoverageJob {
        config: args.config.clone(),
        model: args.model.into(),
        noise: args.noise.clone(),
        records: args.records,
        lambda: args.lambda,
        tau_range: args.tau_range.bounds(),
        k0_range: args.k0_range.bounds(),
        seed: args.seed,
    };
    czm_fit::doe::check_lambda(job.lambda)?;
    let folder = open_out(&args.out, "bench uncertainty", &[&args.config])?;
    let run = with_progress(quiet, |p| workflow::bench_coverage(&job, p))?;
    let table = czm_fit::report::write_coverage(folder.path(), &run)?;
    folder.commit()?;
    println!(
        "coverage of the 95 % profile intervals: {} records per noise level, fitted with {} on records of {}",
        job.records, run.models[0], run.models[1]
    );
    print!("{table}");
    println!("{:.1} s; wrote {}", run.seconds, args.out.display());
    Ok(())
}
