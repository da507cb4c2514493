//! `czm-fit --exp FILE --lambda L` and `czm-fit sweep`: the mode I identification.
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};

use super::common::{
    open_out, print_discretization_estimate, print_receipt, print_warnings, stem, with_progress, CacheArgs,
    PlausibilityArgs, RecordArgs,
};
use czm_fit::analysis::{Calibration, CalibrationTarget};
use czm_fit::doe::{CcdKind, Core, Derivatives, Refinement, Scale};
use czm_fit::par::{map_indexed, Par};
use czm_fit::report::{
    uncertainty_lines, write_failed_fit, write_fit, write_sweep, write_table4, FitChecks, OutputFolder,
};
use czm_fit::workflow::{
    self, FactorSpec, FitJob, FixedParameter, ForwardKind, JointRecord, ParamRange, PriorSpec, WorkflowError,
};

// The variants carry no doc comments: clap would list them one per line in `--help`.

/// The forward model, as named on the command line ([`ForwardKind`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    // ForwardKind::Ssph
    Ssph,
    // ForwardKind::Beam
    Beam,
}

impl From<ModelArg> for ForwardKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Ssph => ForwardKind::Ssph,
            ModelArg::Beam => ForwardKind::Beam,
        }
    }
}

/// The central composite design, as named on the command line ([`CcdKind`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DesignArg {
    // CcdKind::Rotatable
    Rotatable,
    // CcdKind::FaceCentred
    FaceCentred,
    // CcdKind::Inscribed
    Inscribed,
}

/// The factorial core of the design, as named on the command line ([`Core`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CoreArg {
    // Core::Auto
    Auto,
    // Core::Full
    Full,
    // Core::Half
    Half,
}

/// How the K₀ range is coded, as named on the command line ([`Scale`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ScaleArg {
    // Scale::Log
    Log,
    // Scale::Linear
    Linear,
}

/// How the surface optimum is refined, as named on the command line ([`Refinement`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RefineArg {
    // Refinement::GaussNewton
    GaussNewton,
    // Refinement::NelderMead
    NelderMead,
}

/// How the refinement differentiates, as named on the command line ([`Derivatives`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DerivativesArg {
    // Derivatives::Direct
    Direct,
    // Derivatives::FiniteDifferences
    FiniteDifferences,
}

/// Options shared by a fit and a sweep.
#[derive(Args, Debug, Clone)]
pub struct FitArgs {
    /// Experimental curve (displacement_mm, load_N, or as --columns maps it), e.g.
    /// experiments/mode1.csv. Repeated: a joint fit of one parameter set to every record
    /// (replicates, other a₀ or widths: the mean of the records' Y of Eq. 5.2), each with
    /// the --config of the same position, or the only --config.
    #[arg(long)]
    pub exp: Vec<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
    #[command(flatten)]
    pub plausibility: PlausibilityArgs,
    #[command(flatten)]
    pub cache: CacheArgs,
    /// Weight λ of E_f in Eq. 5.2 (0 ≤ λ ≤ 1) [default: 0.5]; `sweep` takes --lambdas
    /// instead, and --lambda only with --distributions.
    #[arg(long, allow_hyphen_values = true)]
    pub lambda: Option<f64>,
    /// DCB case (default: the paper's §5.1 specimen, embedded); for a joint fit one per
    /// --exp, in the same order, or one for all.
    #[arg(long)]
    pub config: Vec<PathBuf>,
    /// Forward model: the SSPH/MLPG DCB, or the fast Timoshenko beam on the cohesive foundation.
    #[arg(long, value_enum, default_value_t = ModelArg::Ssph)]
    pub model: ModelArg,
    /// τ_cr range low,high \[MPa\] (coded ±1 of the design) of the bilinear law's default fit
    /// [default: 8,16]; refused with a config whose law has no τ_cr (use --factor).
    #[arg(long, value_name = "LOW,HIGH", allow_hyphen_values = true)]
    pub tau_range: Option<ParamRange>,
    /// K₀ range low,high \[N/mm³\] of the bilinear law's default fit [default: 1500,4500].
    #[arg(long, value_name = "LOW,HIGH", allow_hyphen_values = true)]
    pub k0_range: Option<ParamRange>,
    /// How the K₀ range maps to the design's coded ±1: log (the geometric mean at the centre;
    /// a rotatable design over decades stays positive) or linear [default: log].
    #[arg(long, value_enum)]
    pub k0_scale: Option<ScaleArg>,
    /// A design factor name=low,high[,log|linear], repeated for 1 to 5 factors (one: no design, the
    /// refinement from the centre of its range; 2–5: the central composite design): exactly these
    /// law parameters are fitted (e.g. --factor tau_i=8,16 --factor k0_i=1500,4500 --factor
    /// g_ic=0.3,0.6; tau_cr, k0 and gc are accepted for tau_i, k0_i, g_ic), the others keep
    /// the config's values. Default coding: log for k0*, linear otherwise. Replaces
    /// --tau-range and --k0-range. Without it: τ_cr and K₀ over those ranges for the
    /// bilinear law; g_tip, tau_bridge and g_bridge over the config's values ÷ and × 1.5
    /// (log) for the trilinear law.
    #[arg(long = "factor", value_name = "NAME=LOW,HIGH", allow_hyphen_values = true,
          conflicts_with_all = ["tau_range", "k0_range", "k0_scale"])]
    pub factors: Vec<FactorSpec>,
    /// Factorial core: auto (full 2^k up to 4 factors, the 2^(5−1) half fraction with
    /// E = ABCD for 5), full, or half (5 factors only: resolution V).
    #[arg(long, value_enum, default_value_t = CoreArg::Auto)]
    pub core: CoreArg,
    /// Budget of forward runs for the sequential designs (default: three designs); fewer
    /// than one design's runs is an error.
    #[arg(long)]
    pub max_runs: Option<usize>,
    /// Displacements n of Eq. 5.2.
    #[arg(long, default_value_t = 100)]
    pub n_points: usize,
    /// Centre replicates of the design (≥ 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=9))]
    pub centre: u8,
    /// Design: rotatable, face-centred or inscribed.
    #[arg(long, value_enum, default_value_t = DesignArg::Rotatable)]
    pub design: DesignArg,
    /// Refinement of the surface optimum: gauss-newton (on the residuals of Eq. 5.2 in
    /// log-parameters) or nelder-mead (the simplex); the uncertainty is linearized at the
    /// optimum either way.
    #[arg(long, value_enum, default_value_t = RefineArg::GaussNewton)]
    pub refine: RefineArg,
    /// Gauss–Newton refinements from distinct starts (1 to 16): more than 1 adds a screen of
    /// 10 runs per factor (a Halton set over the given ranges) and refines from the surface
    /// optimum and the best points of the screen and the designs that lie apart; the optimum
    /// of lowest Y is reported, every refinement in fit.json (for three or more factors,
    /// whose objective can have several minima).
    #[arg(long, default_value_t = 1)]
    pub starts: usize,
    /// Derivatives of the Gauss–Newton refinement and of the uncertainty's linearization
    /// (with either refinement): direct (the sensitivities of the forward runs, one run per
    /// record and linearization) or finite-differences (of whole runs, k + 1 per record while
    /// iterating, 2k + 1 for the uncertainty).
    #[arg(long, value_enum, default_value_t = DerivativesArg::Direct)]
    pub derivatives: DerivativesArg,
    /// Fix a law parameter instead of fitting it or taking it from the config, e.g.
    /// --fix k0_i=3846 (G_a/t of the adhesive); any parameter of the law (tau_cr, k0, gc
    /// for the bilinear mode I); repeatable. A fixed default factor leaves the fit.
    #[arg(long = "fix", value_name = "NAME=VALUE")]
    pub fix: Vec<FixedParameter>,
    /// A Gaussian prior on ln of a fitted parameter, NAME=MEDIAN,S with S the standard
    /// deviation of ln θ (e.g. --prior k0_i=3846,0.3: about ±30 %); repeatable.
    #[arg(long = "prior", value_name = "NAME=MEDIAN,S")]
    pub prior: Vec<PriorSpec>,
    /// Do not estimate the forward model's discretization error for the uncertainty (one
    /// run per record at the optimum on spacings × 1.5).
    #[arg(long)]
    pub no_discretization_error: bool,
    /// Take G_Ic from a `czm-fit reduce` summary.json instead of the config.
    #[arg(long)]
    pub gic_from: Option<PathBuf>,
    /// Calibrate the adherend modulus (or an effective a₀) to the record's initial compliance
    /// before fitting, as `czm-fit calibrate` does (K₀ at the centre of --k0-range).
    #[arg(long, value_name = "modulus|crack-length")]
    pub calibrate: Option<CalibrationTarget>,
    /// Relative peak-load error to choose the forward model's spacings for (e.g. 1e-3),
    /// replacing the config's; the optimum is checked on spacings × 1.5 and, if it asks for
    /// finer ones, fitted again on them. Allowed: 1e-5 to 0.05.
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Output folder (default results/fit-<exp>-l<λ>/; a joint fit's
    /// results/fit-<first exp>-joint<n>-l<λ>/, n the records).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl FitArgs {
    /// The job of these arguments.
    fn job(&self) -> Result<FitJob> {
        let (exp, others) = self
            .exp
            .split_first()
            .context("--exp FILE is required (e.g. --exp experiments/mode1.csv)")?;
        anyhow::ensure!(
            self.config.len() <= 1 || self.config.len() == self.exp.len(),
            "--config: one for every record, or one for all (got {} configs for {} records)",
            self.config.len(),
            self.exp.len()
        );
        let config_of = |k: usize| self.config.get(k).or(self.config.first()).cloned();
        Ok(FitJob {
            exp: exp.clone(),
            joint: (others.iter().enumerate())
                .map(|(k, e)| JointRecord {
                    exp: e.clone(),
                    config: config_of(k + 1),
                })
                .collect(),
            format: self.record.format(),
            cleaning: self.record.cleaning(),
            lambda: self.lambda.unwrap_or(czm_fit::doe::DEFAULT_LAMBDA),
            config: config_of(0),
            model: self.model.into(),
            tau_range: self.tau_range,
            k0_range: self.k0_range,
            k0_scale: self.k0_scale.map(|s| match s {
                ScaleArg::Log => Scale::Log,
                ScaleArg::Linear => Scale::Linear,
            }),
            factors: self.factors.clone(),
            core: match self.core {
                CoreArg::Auto => Core::Auto,
                CoreArg::Full => Core::Full,
                CoreArg::Half => Core::Half,
            },
            max_runs: self.max_runs,
            n_points: self.n_points,
            centre: self.centre.into(),
            design: match self.design {
                DesignArg::Rotatable => CcdKind::Rotatable,
                DesignArg::FaceCentred => CcdKind::FaceCentred,
                DesignArg::Inscribed => CcdKind::Inscribed,
            },
            refinement: match self.refine {
                RefineArg::GaussNewton => Refinement::GaussNewton,
                RefineArg::NelderMead => Refinement::NelderMead,
            },
            starts: self.starts,
            derivatives: match self.derivatives {
                DerivativesArg::Direct => Derivatives::Direct,
                DerivativesArg::FiniteDifferences => Derivatives::FiniteDifferences,
            },
            fixed: self.fix.clone(),
            priors: self.prior.iter().map(|p| p.0.clone()).collect(),
            discretization_error: !self.no_discretization_error,
            gic_from: self.gic_from.clone(),
            calibrate: self.calibrate,
            skip_plausibility: self.plausibility.skip_plausibility,
            tolerance: self.tolerance,
            cache: self.cache.choice(),
        })
    }
}

/// The files a fit or sweep reads: the records, the configs, the `--gic-from` summary.
fn inputs(job: &FitJob) -> Vec<&Path> {
    [Some(job.exp.as_path()), job.config.as_deref(), job.gic_from.as_deref()]
        .into_iter()
        .flatten()
        .chain(
            job.joint
                .iter()
                .flat_map(|r| std::iter::once(r.exp.as_path()).chain(r.config.as_deref())),
        )
        .collect()
}

/// Arguments of `czm-fit sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    fit: FitArgs,
    /// The λ values.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 0.5, 1.0], allow_hyphen_values = true)]
    lambdas: Vec<f64>,
    /// Instead of a λ sweep: fit at --lambda for each particle distribution of Table 2
    /// (1: adherend 4×2, dxc 0.1; 2: 2×1, 0.05; 3: 2×1, 0.01), the Table 4 analogue.
    #[arg(long, value_delimiter = ',', conflicts_with = "lambdas")]
    distributions: Vec<usize>,
}

/// `result` of a fit job; when its design had too few runs, the design runs and their
/// reasons are written to `out/failed` first (`fit.json`, `design.csv`; a distribution's into
/// `out/failed/distribution<k>`, a sweep's into `out/failed/l<λ>`), beside the outputs of the
/// last fit that succeeded into `out`, and the error says where.
fn keep_design_runs<T>(
    result: Result<T, WorkflowError>,
    folder: OutputFolder,
    sweep: bool,
) -> Result<(T, OutputFolder)> {
    let e = match result {
        Ok(v) => return Ok((v, folder)),
        Err(e) => e,
    };
    let WorkflowError::Design(partial) = &e else {
        return Err(e.into());
    };
    let sub = Path::new("failed").join(match (partial.distribution, sweep) {
        (Some(k), _) => format!("distribution{k}"),
        (None, true) => format!("l{}", partial.failure.lambda),
        (None, false) => String::new(),
    });
    write_failed_fit(&folder.path().join(&sub), partial)?;
    let shown = folder.out().join(&sub).join("design.csv");
    folder.commit_failure()?;
    Err(anyhow::Error::new(e).context(format!(
        "the fit stopped at its design; each run and its reason are in {}",
        shown.display()
    )))
}

/// The records' part of a default output folder's name: the record's stem, and for a joint
/// fit the first record's with `-joint<n>` (n records), so that it does not replace the
/// first record's own fit.
fn records_stem(job: &FitJob) -> String {
    match job.joint.len() {
        0 => stem(&job.exp),
        others => format!("{}-joint{}", stem(&job.exp), others + 1),
    }
}

/// `czm-fit --exp FILE --lambda L`.
pub fn run_fit(args: &FitArgs, quiet: bool) -> Result<()> {
    let job = args.job()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("results/fit-{}-l{}", records_stem(&job), job.lambda)));
    let folder = open_out(&out, "fit", &inputs(&job))?;
    let (run, folder) = keep_design_runs(with_progress(quiet, |p| workflow::fit(&job, p)), folder, false)?;
    let result = &run.result;
    let checks = FitChecks::of_fit(&run);
    write_fit(
        folder.path(),
        &run.exp,
        &run.exp_label,
        &checks,
        result,
        &run.fitted,
        &run.inputs,
    )?;
    folder.commit()?;
    print_receipt(&run.record_cleaning);
    if run.joint.is_empty() {
        print_calibration(run.calibration.as_ref());
    } else {
        // each record of a joint fit has its own calibration
        for (label, calibration) in std::iter::once((&run.exp_label, &run.calibration))
            .chain(run.joint.iter().map(|j| (&j.exp_label, &j.calibration)))
        {
            if calibration.is_some() {
                print!("{label}: ");
                print_calibration(calibration.as_ref());
            }
        }
    }
    print_warnings(&run.warnings);
    print_discretization_estimate(&run.discretization_check);
    let (s, r) = (&result.surface_optimum, &result.refined);
    println!(
        "λ = {}: P_exp = {:.2} N (smoothed; largest sample {:.2} N)",
        result.lambda, result.p_exp_n, result.p_exp_raw_n
    );
    for note in &result.notes {
        println!("  {note}");
    }
    println!(
        "  surface optimum: {}, Y = {:.5} (E_f {:.5}, E_p {:.5})",
        s.params.describe(),
        s.y,
        s.e_f,
        s.e_p
    );
    println!(
        "  refined:         {}, Y = {:.5} (E_f {:.5}, E_p {:.5})",
        r.params.describe(),
        r.y,
        r.e_f,
        r.e_p
    );
    let labels = std::iter::once(&run.exp_label).chain(run.joint.iter().map(|j| &j.exp_label));
    for (label, parts) in labels.zip(&r.per_record) {
        println!(
            "  record {label}: E_f {:.5}, E_p {:.5}, computed peak {:.2} N",
            parts.e_f, parts.e_p, parts.p_num
        );
    }
    for j in &run.joint {
        for w in &j.warnings {
            println!("warning: {}: {w}", j.exp_label);
        }
    }
    for line in uncertainty_lines(result) {
        println!("  {line}");
    }
    println!(
        "  {} forward runs, {} cache hits ({} from disk), {:.1} s; wrote {}",
        result.forward_runs,
        result.cache_hits + result.cache_disk_hits,
        result.cache_disk_hits,
        result.seconds,
        out.display()
    );
    Ok(())
}

/// Prints the line of a fit's `--calibrate`, if it had one.
fn print_calibration(calibration: Option<&Calibration>) {
    if let Some(c) = calibration {
        println!(
            "calibrated {} = {:.6} {} (config {}) to the record's initial compliance {:.5e} mm/N",
            c.field,
            c.calibrated,
            c.target.unit(),
            c.nominal,
            c.record_compliance_mm_per_n
        );
    }
}

/// `czm-fit sweep --exp FILE --lambdas 0,0.5,1` (Table 3) or `--distributions 1,2,3`
/// (Table 4).
pub fn run_sweep(args: &SweepArgs, quiet: bool) -> Result<()> {
    let job = args.fit.job()?;
    if !args.distributions.is_empty() {
        return run_distributions(args, &job, quiet);
    }
    if let Some(l) = args.fit.lambda {
        bail!("sweep --lambda {l}: a λ sweep takes its values from --lambdas (e.g. --lambdas {l}), --lambda only with --distributions");
    }
    let out = args
        .fit
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("results/sweep-{}", records_stem(&job))));
    let folder = open_out(&out, "sweep", &inputs(&job))?;
    let (run, folder) = keep_design_runs(
        with_progress(quiet, |p| workflow::sweep(&job, &args.lambdas, p)),
        folder,
        true,
    )?;
    let table = write_sweep(folder.path(), &run.exp, &run.exp_label, &run.results, &run.curves)?;
    // each λ's folder (its plots) on its own thread
    map_indexed(run.results.len(), Par::default(), |k| {
        let (r, c) = (&run.results[k], &run.curves[k]);
        let dir = folder.path().join(format!("l{}", r.lambda));
        write_fit(
            &dir,
            &run.exp,
            &run.exp_label,
            &FitChecks::of_sweep(&run, k),
            r,
            c,
            &run.inputs,
        )
    })
    .into_iter()
    .collect::<Result<Vec<()>, _>>()?;
    folder.commit()?;
    print_receipt(&run.record_cleaning);
    print_calibration(run.calibration.as_ref());
    print_warnings(&run.plausibility.warnings);
    // each λ's own: its fit's (quality, large openings, discretization, EXTRAPOLATION, …)
    for (r, warnings) in run.results.iter().zip(&run.warnings) {
        for w in warnings.iter().filter(|w| !run.plausibility.warnings.contains(w)) {
            println!("warning: λ = {}: {w}", r.lambda);
        }
    }
    print!("{table}");
    if let Some(r) = run.results.first() {
        // the intervals are in the table; the correlation, noise and priors once
        let per_parameter = r.uncertainty.as_ref().map_or(0, |u| u.parameters.len());
        for line in uncertainty_lines(r).iter().skip(per_parameter) {
            println!("{line}");
        }
    }
    println!(
        "{} forward runs, {} cache hits ({} from disk), {:.1} s; wrote {}",
        run.forward_runs,
        run.cache_hits + run.cache_disk_hits,
        run.cache_disk_hits,
        run.seconds,
        out.display()
    );
    Ok(())
}

/// `czm-fit sweep --exp FILE --distributions 1,2,3`: the Table 4 analogue.
fn run_distributions(args: &SweepArgs, job: &FitJob, quiet: bool) -> Result<()> {
    let out = args
        .fit
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("results/table4-{}", records_stem(job))));
    let folder = open_out(&out, "sweep --distributions", &inputs(job))?;
    let (run, folder) = keep_design_runs(
        with_progress(quiet, |p| workflow::fit_distributions(job, &args.distributions, p)),
        folder,
        true,
    )?;
    let md = write_table4(folder.path(), &run)?;
    folder.commit()?;
    print_receipt(&run.record_cleaning);
    print!("{md}");
    println!("λ = {}; wrote {}", job.lambda, out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::records_stem;
    use crate::cli::{Cli, Command};

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("czm-fit").chain(args.iter().copied()))
    }

    #[test]
    fn a_range_of_one_or_three_values_is_refused_with_a_clear_message() {
        for (bad, says) in [
            ("10", "got 1 value)"),
            ("8,16,20", "got 3 values"),
            ("8,x", "'x' is not a number"),
        ] {
            let e = parse(&["--exp", "e.csv", "--tau-range", bad]).unwrap_err().to_string();
            assert!(e.contains("--tau-range") && e.contains(says), "{bad}: {e}");
            let e = parse(&["sweep", "--exp", "e.csv", "--k0-range", bad])
                .unwrap_err()
                .to_string();
            assert!(e.contains("--k0-range") && e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn negative_numbers_reach_the_library_checks() {
        let cli = parse(&["--exp", "e.csv", "--lambda", "-0.1", "--tau-range", "-8,16"]).unwrap();
        assert_eq!(
            (cli.fit.lambda, cli.fit.tau_range.map(|r| r.low)),
            (Some(-0.1), Some(-8.0))
        );
        let Some(Command::Sweep(s)) = parse(&["sweep", "--lambdas", "-0.5,1"]).unwrap().command else {
            panic!("not a sweep");
        };
        assert_eq!(s.lambdas, [-0.5, 1.0]);
    }

    #[test]
    fn record_options_become_the_format_and_the_cleaning_of_the_job() {
        use czm_fit::io::Delimiter;
        use czm_fit::reduction::{CleaningOptions, ToeMode};
        let job = parse(&[]).unwrap().fit.record;
        assert_eq!(job.format(), czm_fit::io::RecordFormat::default());
        assert_eq!(job.cleaning(), CleaningOptions::default(), "the library's defaults");
        let cli = parse(&[
            "--exp",
            "e.csv",
            "--columns",
            "opening=Disp,load=Force:kN",
            "--delimiter",
            "tab",
            "--toe",
            "-0.05",
            "--crack-tolerance",
            "0.2",
        ])
        .unwrap();
        let job = cli.fit.job().unwrap();
        assert_eq!(job.format.delimiter, Some(Delimiter::Tab));
        assert_eq!(job.format.columns.unwrap().load.unwrap().column, "Force");
        assert_eq!(
            (job.cleaning.toe, job.cleaning.crack_tolerance),
            (Some(ToeMode::Shift(-0.05)), Some(0.2))
        );
        for (flag, bad, says) in [
            ("--toe", "sideways", "off, auto"),
            ("--columns", "opening=Disp", "opening and load"),
            ("--delimiter", "|", "allowed"),
        ] {
            let e = parse(&["--exp", "e.csv", flag, bad]).unwrap_err().to_string();
            assert!(e.contains(flag) && e.contains(says), "{flag} {bad}: {e}");
        }
        let Some(Command::Sweep(s)) = parse(&["sweep", "--toe", "auto"]).unwrap().command else {
            panic!("not a sweep");
        };
        assert_eq!(s.fit.record.cleaning().toe, Some(ToeMode::Auto));
    }

    #[test]
    fn distributions_refuse_lambdas_and_the_k0_scale_is_chosen() {
        let e = parse(&["sweep", "--exp", "e.csv", "--distributions", "1", "--lambdas", "0,1"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--distributions") && e.contains("--lambdas"), "{e}");
        assert!(parse(&["sweep", "--exp", "e.csv", "--distributions", "1"]).is_ok());
        let job = |args: &[&str]| parse(args).unwrap().fit.job().unwrap();
        assert_eq!(job(&["--exp", "e.csv"]).k0_scale, None, "log: the library's default");
        assert_eq!(
            job(&["--exp", "e.csv", "--k0-scale", "linear"]).k0_scale,
            Some(czm_fit::doe::Scale::Linear)
        );
        let e = parse(&["--exp", "e.csv", "--k0-scale", "decibel"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--k0-scale") && e.contains("log"), "{e}");
    }

    /// A joint fit's default folder is its own: it replaced the first record's single fit.
    #[test]
    fn a_joint_fit_names_its_default_folder_apart_from_the_first_records_fit() {
        let job = |args: &[&str]| parse(args).unwrap().fit.job().unwrap();
        assert_eq!(records_stem(&job(&["--exp", "d/DCB-01.csv"])), "DCB-01");
        let joint = job(&["--exp", "d/DCB-01.csv", "--exp", "DCB-06.csv", "--exp", "DCB-09.csv"]);
        assert_eq!(records_stem(&joint), "DCB-01-joint3");
    }

    #[test]
    fn fit_arguments_become_the_job_with_the_centre_points() {
        let cli = parse(&[
            "--exp",
            "e.csv",
            "--centre",
            "3",
            "--tau-range",
            "9,15",
            "--design",
            "face-centred",
        ])
        .unwrap();
        let job = cli.fit.job().unwrap();
        assert_eq!(job.centre, 3);
        assert_eq!(job.tau_bounds(), [9.0, 15.0]);
        assert_eq!((job.k0_range, job.k0_bounds()), (None, [1500.0, 4500.0]));
        assert_eq!(job.design, czm_fit::doe::CcdKind::FaceCentred);
        let e = parse(&[]).unwrap().fit.job().unwrap_err().to_string();
        assert!(e.contains("--exp FILE is required"), "{e}");
    }

    #[test]
    fn factors_replace_the_two_ranges_and_the_budget_is_passed_on() {
        let job = |args: &[&str]| parse(args).unwrap().fit.job().unwrap();
        let j = job(&[
            "--exp",
            "e.csv",
            "--factor",
            "tau_cr=5,20",
            "--factor",
            "k0=1000,10000",
            "--factor",
            "gc=0.2,0.4",
            "--max-runs",
            "60",
            "--core",
            "full",
        ]);
        assert_eq!(j.factors.len(), 3);
        assert_eq!(
            (j.factors[2].name.as_str(), j.factors[2].range.bounds()),
            ("gc", [0.2, 0.4])
        );
        assert_eq!((j.max_runs, j.core), (Some(60), czm_fit::doe::Core::Full));
        assert!(
            job(&["--exp", "e.csv"]).factors.is_empty(),
            "the paper's two factors by default"
        );
        let e = parse(&["--exp", "e.csv", "--factor", "tau_i=5,20", "--tau-range", "8,16"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--tau-range") && e.contains("--factor"), "{e}");
        let e = parse(&["--exp", "e.csv", "--factor", "tau_i"]).unwrap_err().to_string();
        assert!(e.contains("--factor") && e.contains("name=low,high"), "{e}");
    }
}
