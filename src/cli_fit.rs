//! CLI of the identification: `czm-fit --exp FILE --lambda L` and `czm-fit sweep`.
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use czm_fit::doe::{fit, sweep, CcdKind, FitOptions, ForwardModel, ModeIForward, Region, RunCache, TargetCurve};
use czm_fit::io::{read_dcb_config, read_load_curve};
use czm_fit::par::Par;
use czm_fit::report::{write_fit, write_sweep};
use czm_fit::specimen::DcbConfig;

/// The paper's §5.1 specimen (a₀ = 50, G_Ic = 0.4663, zero thickness), used without --config.
const DEFAULT_SPECIMEN: &str = include_str!("../configs/paper_mode1_a50.toml");

/// Options shared by a fit and a sweep.
#[derive(Args, Debug, Clone)]
pub struct FitArgs {
    /// Experimental curve (displacement_mm, load_N), e.g. experiments/mode1.csv.
    #[arg(long)]
    pub exp: Option<PathBuf>,
    /// Weight λ of E_f in Eq. 5.2 (0 ≤ λ ≤ 1).
    #[arg(long, default_value_t = 0.5)]
    pub lambda: f64,
    /// DCB case (default: the paper's §5.1 specimen, embedded).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Forward model: the SSPH/MLPG DCB, or the fast Timoshenko beam on the cohesive foundation.
    #[arg(long, default_value = "ssph", value_parser = ["ssph", "beam"])]
    pub model: String,
    /// τ_cr range low,high [MPa] (coded ±1 of the design).
    #[arg(long, value_delimiter = ',', default_values_t = [8.0, 16.0])]
    pub tau_range: Vec<f64>,
    /// K₀ range low,high [N/mm³].
    #[arg(long, value_delimiter = ',', default_values_t = [1500.0, 4500.0])]
    pub k0_range: Vec<f64>,
    /// Displacements n of Eq. 5.2.
    #[arg(long, default_value_t = 100)]
    pub n_points: usize,
    /// Centre replicates of the design (≥ 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=9))]
    pub centre: u8,
    /// Design: rotatable, face-centred or inscribed.
    #[arg(long, default_value = "rotatable", value_parser = ["rotatable", "face-centred", "inscribed"])]
    pub design: String,
    /// Take G_Ic from a `czm-fit reduce` summary.json instead of the config.
    #[arg(long)]
    pub gic_from: Option<PathBuf>,
    /// Output folder (default results/fit-<exp>-l<λ>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of `czm-fit sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    fit: FitArgs,
    /// The λ values.
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 0.5, 1.0])]
    lambdas: Vec<f64>,
    /// Instead of a λ sweep: fit at --lambda for each particle distribution of Table 2
    /// (1: adherend 4×2, dxc 0.1; 2: 2×1, 0.05; 3: 2×1, 0.01), the Table 4 analogue.
    #[arg(long, value_delimiter = ',', value_parser = clap::value_parser!(u8).range(1..=3))]
    distributions: Vec<u8>,
}

/// Table 2 of the paper: adherend (dx, dy) and cohesive dxc [mm].
const TABLE2: [([f64; 2], f64); 3] = [([4.0, 2.0], 0.1), ([2.0, 1.0], 0.05), ([2.0, 1.0], 0.01)];

struct Prepared {
    cfg: DcbConfig,
    exp: TargetCurve,
    exp_path: PathBuf,
    model: Box<dyn ForwardModel>,
    opts: FitOptions,
}

fn prepare(args: &FitArgs) -> Result<Prepared> {
    prepare_with(args, None)
}

/// Like [`prepare`], with the adherend and cohesive spacings of a Table 2 distribution.
fn prepare_with(args: &FitArgs, distribution: Option<([f64; 2], f64)>) -> Result<Prepared> {
    let exp_path = args
        .exp
        .clone()
        .context("--exp FILE is required (e.g. --exp experiments/mode1.csv)")?;
    let mut cfg = match &args.config {
        Some(p) => read_dcb_config(p)?,
        None => toml::from_str::<DcbConfig>(DEFAULT_SPECIMEN).context("embedded default specimen")?,
    };
    if let Some(p) = &args.gic_from {
        cfg.cohesive.g_ic_n_per_mm = czm_fit::io::gic_from_summary(p)?;
    }
    if let Some((adherend, dxc)) = distribution {
        cfg.discretization.adherend = adherend;
        cfg.discretization.crack_path_dx = None;
        cfg.discretization.cohesive = dxc;
    }
    let exp = TargetCurve::new(read_load_curve(&exp_path)?).with_context(|| format!("{}", exp_path.display()))?;
    let cfg = cfg.covering(exp.range()[1]);
    cfg.validate()?;
    let region = Region::new(
        [args.tau_range[0], args.tau_range[1]],
        [args.k0_range[0], args.k0_range[1]],
    )?;
    let kind = match args.design.as_str() {
        "face-centred" => CcdKind::FaceCentred,
        "inscribed" => CcdKind::Inscribed,
        _ => CcdKind::Rotatable,
    };
    let opts = FitOptions {
        kind,
        n_points: args.n_points,
        ..FitOptions::new(region)
    };
    let model: Box<dyn ForwardModel> = if args.model == "beam" {
        Box::new(ModeIForward::beam(&cfg)?)
    } else {
        Box::new(ModeIForward::ssph(&cfg, Par::default())?)
    };
    Ok(Prepared {
        cfg,
        exp,
        exp_path,
        model,
        opts,
    })
}

/// The curve at a fit's refined optimum: the fit ran it already, so it comes from the cache.
fn optimum_curve(p: &Prepared, cache: &RunCache, r: &czm_fit::doe::FitResult) -> Result<czm_fit::solver::Curve> {
    let run = cache.curve(p.model.as_ref(), r.refined.tau_cr_mpa, r.refined.k0_n_per_mm3);
    run.map(|c| (*c).clone())
        .map_err(|e| anyhow::anyhow!("forward run at the optimum: {e}"))
}

fn default_out(exp: &Path, lambda: f64) -> PathBuf {
    let stem = exp
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "exp".into());
    PathBuf::from(format!("results/fit-{stem}-l{lambda}"))
}

fn inputs_json(p: &Prepared, args: &FitArgs) -> serde_json::Value {
    serde_json::json!({
        "experiment": p.exp_path.display().to_string(),
        "config": args.config.as_ref().map_or("embedded paper_mode1_a50".to_string(), |c| c.display().to_string()),
        "g_ic_n_per_mm": p.cfg.cohesive.g_ic_n_per_mm,
        "options": p.opts,
        "model": p.model.describe(),
    })
}

/// `czm-fit --exp FILE --lambda L`.
pub fn run_fit(args: &FitArgs, quiet: bool) -> Result<()> {
    if !(0.0..=1.0).contains(&args.lambda) {
        bail!("--lambda {}: λ must lie in [0, 1]", args.lambda);
    }
    let p = prepare(args)?;
    // Design points run in parallel; each forward run stays on one thread.
    faer::set_global_parallelism(faer::Par::Seq);
    let cache = RunCache::default();
    let bar = crate::progress(quiet, 9 + 40, "forward runs");
    let result = fit(p.model.as_ref(), &p.exp, args.lambda, &p.opts, &cache, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let fitted = optimum_curve(&p, &cache, &result)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&p.exp_path, args.lambda));
    write_fit(
        &out,
        &p.exp,
        &czm_fit::io::record_label(&p.exp_path)?,
        &result,
        &fitted,
        &inputs_json(&p, args),
    )?;
    let (s, r) = (result.surface_optimum, result.refined);
    println!(
        "λ = {}: P_exp = {:.2} N (smoothed; largest sample {:.2} N)",
        result.lambda, result.p_exp_n, result.p_exp_raw_n
    );
    for note in &result.notes {
        println!("  {note}");
    }
    println!(
        "  surface optimum: τ_cr = {:.3} MPa, K₀ = {:.1} N/mm³, Y = {:.5} (E_f {:.5}, E_p {:.5})",
        s.tau_cr_mpa, s.k0_n_per_mm3, s.y, s.e_f, s.e_p
    );
    println!(
        "  refined:         τ_cr = {:.3} MPa, K₀ = {:.1} N/mm³, Y = {:.5} (E_f {:.5}, E_p {:.5})",
        r.tau_cr_mpa, r.k0_n_per_mm3, r.y, r.e_f, r.e_p
    );
    println!(
        "  {} forward runs, {} cache hits, {:.1} s; wrote {}",
        result.forward_runs,
        result.cache_hits,
        result.seconds,
        out.display()
    );
    Ok(())
}

/// `czm-fit sweep --exp FILE --distributions 1,2,3`: the Table 4 analogue (E_f, E_p at λ
/// per particle distribution).
fn run_distributions(args: &SweepArgs, quiet: bool) -> Result<()> {
    if !(0.0..=1.0).contains(&args.fit.lambda) {
        bail!("--lambda {}: λ must lie in [0, 1]", args.fit.lambda);
    }
    faer::set_global_parallelism(faer::Par::Seq);
    let mut rows = Vec::new();
    let mut stem = String::new();
    for &k in &args.distributions {
        let (adherend, dxc) = TABLE2[k as usize - 1];
        let p = prepare_with(&args.fit, Some((adherend, dxc)))?;
        stem = p
            .exp_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let cache = RunCache::default();
        let bar = crate::progress(quiet, 9 + 60, &format!("distribution {k}"));
        let r = fit(p.model.as_ref(), &p.exp, args.fit.lambda, &p.opts, &cache, &|| {
            bar.inc(1)
        })?;
        bar.finish_and_clear();
        rows.push((k, adherend, dxc, r));
    }
    let out = args
        .fit
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("results/table4-{stem}")));
    let mut csv = String::from("distribution,adherend_dx_mm,adherend_dy_mm,cohesive_dxc_mm,tau_cr_mpa,k0_n_per_mm3,e_f,e_p,y,forward_runs,seconds\n");
    let mut md = String::from("| distribution | adherend (dx, dy) | dxc | τ_cr (MPa) | K₀ (N/mm³) | E_f | E_p | seconds |\n|---|---|---|---|---|---|---|---|\n");
    for (k, a, dxc, r) in &rows {
        let o = r.refined;
        csv.push_str(&format!(
            "{k},{},{},{dxc},{},{},{:e},{:e},{:e},{},{:.2}\n",
            a[0], a[1], o.tau_cr_mpa, o.k0_n_per_mm3, o.e_f, o.e_p, o.y, r.forward_runs, r.seconds
        ));
        md.push_str(&format!(
            "| {k} | {}, {} | {dxc} | {:.2} | {:.0} | {:.4} | {:.4} | {:.1} |\n",
            a[0], a[1], o.tau_cr_mpa, o.k0_n_per_mm3, o.e_f, o.e_p, r.seconds
        ));
    }
    std::fs::create_dir_all(&out).with_context(|| format!("{}", out.display()))?;
    std::fs::write(out.join("table4.csv"), &csv).with_context(|| format!("{}", out.display()))?;
    std::fs::write(out.join("table4.md"), &md).with_context(|| format!("{}", out.display()))?;
    print!("{md}");
    println!("λ = {}; wrote {}", args.fit.lambda, out.display());
    Ok(())
}

/// `czm-fit sweep --exp FILE --lambdas 0,0.5,1`: the Table 3 analogue.
pub fn run_sweep(args: &SweepArgs, quiet: bool) -> Result<()> {
    if !args.distributions.is_empty() {
        return run_distributions(args, quiet);
    }
    if let Some(l) = args.lambdas.iter().find(|l| !(0.0..=1.0).contains(*l)) {
        bail!("--lambdas: {l} is outside [0, 1]");
    }
    let p = prepare(&args.fit)?;
    faer::set_global_parallelism(faer::Par::Seq);
    let cache = RunCache::default();
    let bar = crate::progress(quiet, args.lambdas.len() * 49, "forward runs");
    let t0 = std::time::Instant::now();
    let results = sweep(p.model.as_ref(), &p.exp, &args.lambdas, &p.opts, &cache, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let curves = results
        .iter()
        .map(|r| optimum_curve(&p, &cache, r))
        .collect::<Result<Vec<_>>>()?;
    let stem = p
        .exp_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let out = args
        .fit
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("results/sweep-{stem}")));
    let label = czm_fit::io::record_label(&p.exp_path)?;
    write_sweep(&out, &p.exp, &label, &results, &curves)?;
    for (r, c) in results.iter().zip(&curves) {
        write_fit(
            &out.join(format!("l{}", r.lambda)),
            &p.exp,
            &label,
            r,
            c,
            &inputs_json(&p, &args.fit),
        )?;
    }
    println!("| λ | τ_cr (MPa) | K₀ (N/mm³) | E_f | E_p | Y |");
    for r in &results {
        let o = r.refined;
        println!(
            "| {} | {:.2} | {:.0} | {:.4} | {:.4} | {:.4} |",
            r.lambda, o.tau_cr_mpa, o.k0_n_per_mm3, o.e_f, o.e_p, o.y
        );
    }
    println!(
        "{} forward runs, {} cache hits, {:.1} s; wrote {}",
        cache.forward_runs(),
        cache.hits(),
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
