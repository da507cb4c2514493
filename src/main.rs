//! `czm-fit` command line: parse, call the library, write results.
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use czm_fit::par::Par;
use czm_fit::weak_form::MlpgParams;

mod cli_bench;
mod cli_fit;
mod cli_forward;
mod cli_mode2;
mod cli_reduce;

/// Cohesive-zone parameter identification for adhesive DCB joints (SSPH/MLPG meshless method).
#[derive(Parser, Debug)]
#[command(name = "czm-fit", version, about)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    /// No progress bars.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Option<Command>,
    /// Without a subcommand: fit (τ_cr, K₀) to an experiment, e.g. `czm-fit --exp experiments/mode1.csv --lambda 0.5`.
    #[command(flatten)]
    fit: cli_fit::FitArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Verification studies (manufactured solution, patch tests).
    #[command(subcommand)]
    Verify(Verify),
    /// Benchmarks: run time against error.
    #[command(subcommand)]
    Bench(Bench),
    /// Reduce DCB test records with corrected beam theory (Eqs. 3.1–3.4, 6.1).
    Reduce(cli_reduce::ReduceArgs),
    /// Forward run of a DCB case: curve.csv, summary.json, curve.png.
    Simulate(cli_forward::SimulateArgs),
    /// Fits at several λ with one cache of forward runs: the Table 3 analogue.
    Sweep(cli_fit::SweepArgs),
    /// Mode II fit (§5.2): τ_II by E_f over the nearly linear part, K₀_II and G_IIc fixed.
    FitMode2(cli_mode2::FitMode2Args),
}

#[derive(Subcommand, Debug)]
enum Verify {
    /// Manufactured solution of §4.1 (Eq. 4.1): errors, convergence rates, Fig. 3 analogue.
    Mms(MmsArgs),
    /// One-at-a-time sensitivity of the MMS errors to the numerical parameters.
    Sensitivity(MmsArgs),
    /// Quadratic patch test and bimaterial patch test with the jump function.
    Patch,
    /// Cohesive patch test of §4.2 (Fig. 5): reaction per area against the law.
    Cohesive(cli_forward::CohesiveArgs),
    /// Pirondi/Alfano DCB of §4.3 (Fig. 6) against the independent reference.
    Pirondi(cli_forward::PirondiArgs),
}

#[derive(Subcommand, Debug)]
enum Bench {
    /// Per grid: particles, DOFs, time for neighbours, basis, assembly, factorization and solve, and the error.
    Mms(MmsArgs),
    /// DCB forward model: run time against error for a ladder of distributions.
    Forward(cli_forward::BenchForwardArgs),
    /// Table 5 cases (mixed mode, mode II): time against peak error vs their finest runs.
    Table5(cli_forward::BenchTable5Args),
    /// Stress tests of numerical stability: each case's outcome against its expectation.
    Stress(cli_bench::BenchStressArgs),
    /// The fit of §5.1 on every level of the ladders: time against parameter error.
    Fit(cli_bench::BenchFitArgs),
    /// The λ sweep (Table 3) on every level of the ladders: time against parameter error.
    Sweep(cli_bench::BenchFitArgs),
}

#[derive(Args, Debug)]
struct MmsArgs {
    /// Output folder.
    #[arg(long, default_value = "results/mms")]
    out: PathBuf,
    /// Grids as NXxNY, comma separated (default: 11x9,21x9,21x11,41x21,81x41,161x81).
    #[arg(long, value_delimiter = ',', value_parser = parse_grid)]
    grids: Vec<[usize; 2]>,
    /// Jitter every interior particle by up to this fraction of the spacing (0 ≤ j < 0.5).
    #[arg(long, default_value_t = 0.0)]
    jitter: f64,
    /// Support half-width / spacing (1.5 ≤ κ ≤ 6).
    #[arg(long)]
    support_factor: Option<f64>,
    /// Subdomain half-width / spacing (0.25 ≤ β ≤ 1.5).
    #[arg(long)]
    subdomain_factor: Option<f64>,
    /// Gauss points per direction (2 ≤ n ≤ 20).
    #[arg(long)]
    quadrature_points: Option<usize>,
    /// Run serially (the default is parallel over particles).
    #[arg(long)]
    serial: bool,
}

fn parse_grid(s: &str) -> Result<[usize; 2], String> {
    let (a, b) = s
        .split_once('x')
        .ok_or_else(|| format!("grid '{s}': expected NXxNY, e.g. 21x11"))?;
    let n = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("grid '{s}': '{t}' is not a whole number"))
    };
    let g = [n(a)?, n(b)?];
    if g[0] < 3 || g[1] < 3 {
        return Err(format!("grid '{s}': need at least 3 particles per direction"));
    }
    Ok(g)
}

impl MmsArgs {
    fn params(&self) -> Result<MlpgParams> {
        let mut p = MlpgParams::default();
        if let Some(v) = self.support_factor {
            p.approx.support_factor = v;
        }
        if let Some(v) = self.subdomain_factor {
            p.subdomain_factor = v;
        }
        if let Some(v) = self.quadrature_points {
            p.quadrature_points = v;
        }
        p.validate()?;
        Ok(p)
    }

    fn grids(&self) -> Vec<[usize; 2]> {
        if self.grids.is_empty() {
            czm_fit::verify::default_grids()
        } else {
            self.grids.clone()
        }
    }

    fn par(&self) -> Par {
        if self.serial {
            Par::Seq
        } else {
            Par::default()
        }
    }
}

pub(crate) fn progress(quiet: bool, len: usize, what: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed_precise}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

fn verify_mms(args: &MmsArgs, quiet: bool) -> Result<()> {
    let (params, grids) = (args.params()?, args.grids());
    let bar = progress(quiet, grids.len(), "MMS grids");
    let (study, profiles) = czm_fit::verify::run_mms_study(&grids, args.jitter, params, args.par(), &|| bar.inc(1))?;
    bar.finish_and_clear();
    czm_fit::report::write_mms_study(&args.out, &study, &profiles)?;
    println!(
        "{:>9} {:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>8}",
        "grid", "particles", "err_u", "err_sigma", "err_s11", "err_s22", "err_s12", "seconds"
    );
    for l in &study.levels {
        let e = &l.errors;
        println!(
            "{:>9} {:>9} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>8.2}",
            format!("{}x{}", l.nx, l.ny),
            l.n_particles,
            e.err_u_l2,
            e.err_sigma_l2,
            e.err_s11_l2,
            e.err_s22_l2,
            e.err_s12_l2,
            l.seconds
        );
    }
    for r in &study.rates {
        println!(
            "rate {}x{} -> {}x{}: u {:.3}, sigma {:.3}",
            r.from[0], r.from[1], r.to[0], r.to[1], r.rate_u, r.rate_sigma
        );
    }
    println!("wrote {}", args.out.join("summary.json").display());
    Ok(())
}

fn verify_sensitivity(args: &MmsArgs, quiet: bool) -> Result<()> {
    let params = args.params()?;
    let grids = if args.grids.is_empty() {
        vec![[21, 11], [41, 21], [81, 41]]
    } else {
        args.grids.clone()
    };
    let n = czm_fit::verify::sensitivity_variations(params).len() * grids.len();
    let bar = progress(quiet, n, "sensitivity runs");
    let rows = czm_fit::verify::run_sensitivity(params, &grids, args.jitter, args.par(), &|| bar.inc(1))?;
    bar.finish_and_clear();
    czm_fit::report::write_sensitivity(&args.out, &rows)?;
    println!(
        "{:<18} {:>8} {:>9} {:>11} {:>11} {:>8} {:>8}",
        "parameter", "value", "grid", "err_u", "err_sigma", "rate_u", "seconds"
    );
    for r in &rows {
        for (k, l) in r.levels.iter().enumerate() {
            let rate = if k > 0 {
                r.rates
                    .get(k - 1)
                    .map(|x| format!("{:.2}", x.rate_u))
                    .unwrap_or_default()
            } else {
                String::new()
            };
            println!(
                "{:<18} {:>8} {:>9} {:>11.3e} {:>11.3e} {:>8} {:>8.2}",
                r.parameter,
                r.value,
                format!("{}x{}", l.nx, l.ny),
                l.errors.err_u_l2,
                l.errors.err_sigma_l2,
                rate,
                l.seconds
            );
        }
    }
    println!("wrote {}", args.out.join("sensitivity.csv").display());
    Ok(())
}

fn bench_mms(args: &MmsArgs, quiet: bool) -> Result<()> {
    let (params, grids) = (args.params()?, args.grids());
    let bar = progress(quiet, grids.len(), "benchmark grids");
    let (study, _) = czm_fit::verify::run_mms_study(&grids, args.jitter, params, args.par(), &|| bar.inc(1))?;
    bar.finish_and_clear();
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

fn verify_patch() -> Result<()> {
    use czm_fit::basis::JumpShape;
    use czm_fit::specimen::manufactured_spec;
    use czm_fit::weak_form::ElasticModel;
    let (model, field) = czm_fit::samples::quadratic_patch(11, 9, 0.3).context("quadratic patch")?;
    let sol = model.solve()?;
    let errors = czm_fit::verify::relative_l2_errors(&sol, &field, czm_fit::verify::ERROR_CELLS, Par::default())?;
    println!(
        "quadratic patch, 11x9 jittered 30 %: err_u {:.2e}, err_sigma {:.2e}",
        errors.err_u_l2, errors.err_sigma_l2
    );
    for (name, jump) in [
        ("ramp", Some(JumpShape::Ramp)),
        ("cubic d_m=4h", Some(JumpShape::Cubic { dm_factor: 4.0 })),
        ("none", None),
    ] {
        let case = czm_fit::samples::bimaterial_case(21, 6, 1.0, 10.0, 5.0)?;
        let mut params = MlpgParams::default();
        params.approx.jump = jump;
        let model = ElasticModel::build(manufactured_spec(&case, params), Par::default())?;
        let sol = model.solve()?;
        let e = czm_fit::verify::relative_l2_errors(
            &sol,
            case.field.as_ref(),
            czm_fit::verify::ERROR_CELLS,
            Par::default(),
        )?;
        println!(
            "bimaterial patch (Al/epoxy, tension + shear), jump {name:<13}: err_u {:.2e}, err_sigma {:.2e}",
            e.err_u_l2, e.err_sigma_l2
        );
    }
    Ok(())
}

/// Output piped into a reader that closes early (`czm-fit … | head`) ends the process quietly,
/// as Unix tools do, instead of panicking in `println!`.
fn quiet_on_broken_pipe() {
    #[cfg(unix)]
    // SAFETY: restores the default disposition of SIGPIPE before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> Result<()> {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    let Some(command) = &cli.command else {
        return cli_fit::run_fit(&cli.fit, cli.quiet);
    };
    match command {
        Command::Verify(Verify::Mms(a)) => verify_mms(a, cli.quiet),
        Command::Verify(Verify::Sensitivity(a)) => verify_sensitivity(a, cli.quiet),
        Command::Verify(Verify::Patch) => verify_patch(),
        Command::Bench(Bench::Mms(a)) => bench_mms(a, cli.quiet),
        Command::Reduce(a) => cli_reduce::run(a),
        Command::Simulate(a) => cli_forward::simulate(a),
        Command::Sweep(a) => cli_fit::run_sweep(a, cli.quiet),
        Command::FitMode2(a) => cli_mode2::fit_mode2_command(a, cli.quiet),
        Command::Verify(Verify::Cohesive(a)) => cli_forward::verify_cohesive(a),
        Command::Verify(Verify::Pirondi(a)) => cli_forward::verify_pirondi(a, cli.quiet),
        Command::Bench(Bench::Forward(a)) => cli_forward::bench_forward(a, cli.quiet),
        Command::Bench(Bench::Table5(a)) => cli_forward::bench_table5(a, cli.quiet),
        Command::Bench(Bench::Stress(a)) => cli_bench::bench_stress(a, cli.quiet),
        Command::Bench(Bench::Fit(a)) => cli_bench::bench_identification(a, false, cli.quiet),
        Command::Bench(Bench::Sweep(a)) => cli_bench::bench_identification(a, true, cli.quiet),
    }
}
