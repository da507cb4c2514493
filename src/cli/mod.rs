//! The command line: one file per subcommand, each parsing its arguments into a job,
//! making one call into [`czm_fit::workflow`], then writing the results with
//! [`czm_fit::report`] and printing them.
use anyhow::Result;
use clap::{Parser, Subcommand};

mod bench;
mod calibrate;
mod campaign;
mod common;
mod fit;
mod fit_mode2;
mod reduce;
mod simulate;
mod verify;

/// Cohesive-zone parameter identification for adhesive DCB joints (SSPH/MLPG meshless method).
#[derive(Parser, Debug)]
#[command(name = "czm-fit", version, about)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// No progress bars.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Option<Command>,
    /// Without a subcommand: fit (τ_cr, K₀) to an experiment, e.g. `czm-fit --exp experiments/mode1.csv --lambda 0.5`.
    #[command(flatten)]
    fit: fit::FitArgs,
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
    Reduce(reduce::ReduceArgs),
    /// Calibrate the adherend modulus (or an effective a₀) to a record's initial compliance.
    Calibrate(calibrate::CalibrateArgs),
    /// Forward run of a DCB case: curve.csv, summary.json, curve.png.
    Simulate(simulate::SimulateArgs),
    /// Fits at several λ with one cache of forward runs: the Table 3 analogue.
    Sweep(fit::SweepArgs),
    /// Mode II fit (§5.2): τ_II by E_f over the nearly linear part, K₀_II and G_IIc fixed.
    FitMode2(fit_mode2::FitMode2Args),
    /// Campaigns of many specimens: plan, run (locally or as a Slurm array), status, collect.
    #[command(subcommand)]
    Campaign(campaign::CampaignCommand),
}

#[derive(Subcommand, Debug)]
enum Verify {
    /// Manufactured solution of §4.1 (Eq. 4.1): errors, convergence rates, Fig. 3 analogue.
    Mms(verify::MmsArgs),
    /// One-at-a-time sensitivity of the MMS errors to the numerical parameters.
    Sensitivity(verify::MmsArgs),
    /// Quadratic patch test and bimaterial patch test with the jump function.
    Patch,
    /// Cohesive patch test of §4.2 (Fig. 5): reaction per area against the law.
    Cohesive(verify::CohesiveArgs),
    /// Pirondi/Alfano DCB of §4.3 (Fig. 6) against the independent reference.
    Pirondi(verify::PirondiArgs),
}

#[derive(Subcommand, Debug)]
enum Bench {
    /// Per grid: particles, DOFs, time for neighbours, basis, assembly, factorization and solve, and the error.
    Mms(verify::MmsArgs),
    /// DCB forward model: run time against error for a ladder of distributions.
    Forward(bench::BenchForwardArgs),
    /// Table 5 cases (mixed mode, mode II): time against peak error vs their finest runs.
    Table5(bench::BenchTable5Args),
    /// Stress tests of numerical stability: each case's outcome against its expectation.
    Stress(bench::BenchStressArgs),
    /// The fit of §5.1 on every level of the ladders: time against parameter error.
    Fit(bench::BenchFitArgs),
    /// The λ sweep (Table 3) on every level of the ladders: time against parameter error.
    Sweep(bench::BenchFitArgs),
    /// Coverage of the fit's 95 % intervals on synthetic records of a finer model.
    Uncertainty(bench::BenchUncertaintyArgs),
}

impl Cli {
    /// The command line of `args` (the program name first), with `-q`/`--quiet` accepted
    /// before a subcommand as well as after it (`czm-fit -q verify patch`). The top-level
    /// arguments of the default fit conflict with subcommands (so that `czm-fit --exp F
    /// simulate …` is refused, not half ignored), and clap counts the global `--quiet` among
    /// them: a leading one is moved behind the subcommand's name before parsing.
    ///
    /// # Errors
    /// clap's error for a command line it refuses.
    pub fn parse_args(args: impl IntoIterator<Item = std::ffi::OsString>) -> Result<Self, clap::Error> {
        use clap::CommandFactory;
        let mut args: Vec<std::ffi::OsString> = args.into_iter().collect();
        let is_quiet = |a: &std::ffi::OsString| a == "-q" || a == "--quiet";
        let leading = args.iter().skip(1).take_while(|a| is_quiet(a)).count();
        let command = Self::command();
        let names_subcommand = |a: &std::ffi::OsString| {
            let a = a.to_string_lossy();
            command
                .get_subcommands()
                .any(|s| s.get_name() == a || s.get_all_aliases().any(|n| n == a))
        };
        if leading > 0 && args.get(1 + leading).is_some_and(names_subcommand) {
            args[1..=1 + leading].rotate_left(leading);
        }
        Self::try_parse_from(args)
    }
}

/// Runs the command of `cli`.
pub fn run(cli: &Cli) -> Result<()> {
    let quiet = cli.quiet;
    let Some(command) = &cli.command else {
        return fit::run_fit(&cli.fit, quiet);
    };
    match command {
        Command::Verify(Verify::Mms(a)) => verify::mms(a, quiet),
        Command::Verify(Verify::Sensitivity(a)) => verify::sensitivity(a, quiet),
        Command::Verify(Verify::Patch) => verify::patch(),
        Command::Verify(Verify::Cohesive(a)) => verify::cohesive(a),
        Command::Verify(Verify::Pirondi(a)) => verify::pirondi(a, quiet),
        Command::Bench(Bench::Mms(a)) => bench::mms(a, quiet),
        Command::Bench(Bench::Forward(a)) => bench::forward(a, quiet),
        Command::Bench(Bench::Table5(a)) => bench::table5(a, quiet),
        Command::Bench(Bench::Stress(a)) => bench::stress(a, quiet),
        Command::Bench(Bench::Fit(a)) => bench::identification(a, false, quiet),
        Command::Bench(Bench::Sweep(a)) => bench::identification(a, true, quiet),
        Command::Bench(Bench::Uncertainty(a)) => bench::uncertainty(a, quiet),
        Command::Reduce(a) => reduce::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Simulate(a) => simulate::simulate(a),
        Command::Sweep(a) => fit::run_sweep(a, quiet),
        Command::FitMode2(a) => fit_mode2::fit_mode2_command(a, quiet),
        Command::Campaign(c) => campaign::run(c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::parse_args(std::iter::once("czm-fit").chain(args.iter().copied()).map(Into::into))
    }

    #[test]
    fn quiet_goes_before_or_after_a_subcommand() {
        for args in [
            &["-q", "verify", "patch"][..],
            &["verify", "-q", "patch"],
            &["--quiet", "verify", "patch"],
        ] {
            let cli = parse(args).unwrap_or_else(|e| panic!("{args:?}: {e}"));
            assert!(
                cli.quiet && matches!(cli.command, Some(Command::Verify(Verify::Patch))),
                "{args:?}"
            );
        }
        let fit = parse(&["-q", "--exp", "m.csv"]).unwrap();
        assert!(fit.quiet && fit.command.is_none() && fit.fit.exp.len() == 1);
        // a fit argument before a subcommand is still refused
        assert!(parse(&["--exp", "m.csv", "verify", "patch"]).is_err());
    }
}
