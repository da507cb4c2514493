//! CLI of the mode II identification: `czm-fit fit-mode2` (§5.2, Fig. 11).
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;

use czm_fit::doe::{fit_mode2, DcbMode2Forward, Mode2Options};
use czm_fit::io::{giic_from_summary, read_curve_records, read_dcb_config};
use czm_fit::par::Par;
use czm_fit::report::write_mode2_fit;
use czm_fit::specimen::DcbConfig;

/// The paper's specimen in pure mode II (a₀ = 80, vise clamp), embedded.
const DEFAULT_SPECIMEN: &str = include_str!("../configs/mode2_a80.toml");

/// Arguments of `czm-fit fit-mode2`.
#[derive(Args, Debug)]
pub struct FitMode2Args {
    /// Mode II record: delta1_mm,delta2_mm,load1_N,load2_N (top-arm δ₁ and F₁ are fitted).
    #[arg(long)]
    exp: PathBuf,
    /// DCB case with specimen.ratio_r = −1 (default: configs/mode2_a80.toml, embedded).
    #[arg(long)]
    config: Option<PathBuf>,
    /// K₀_II [N/mm³] instead of the config's (the paper's 1105 by default).
    #[arg(long, conflicts_with = "k0_ii_from_shear")]
    k0_ii: Option<f64>,
    /// K₀_II = G_adhesive/t = E/(2(1+ν))/t from --adhesive-e, --adhesive-nu, --adhesive-t.
    #[arg(long)]
    k0_ii_from_shear: bool,
    /// Adhesive Young's modulus for --k0-ii-from-shear [MPa].
    #[arg(long, default_value_t = 3000.0)]
    adhesive_e: f64,
    /// Adhesive Poisson's ratio for --k0-ii-from-shear.
    #[arg(long, default_value_t = 0.3)]
    adhesive_nu: f64,
    /// Adhesive thickness for --k0-ii-from-shear [mm].
    #[arg(long, default_value_t = 0.3)]
    adhesive_t: f64,
    /// G_IIc [N/mm] instead of the config's.
    #[arg(long, conflicts_with = "giic_from")]
    giic: Option<f64>,
    /// G_IIc from a `czm-fit reduce` summary.json (pooled mode II plateau).
    #[arg(long)]
    giic_from: Option<PathBuf>,
    /// Search interval of τ_II [MPa], as LO,HI.
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [10.0, 80.0])]
    tau_range: Vec<f64>,
    /// Secant-stiffness drop that ends the nearly linear part (0 < drop < 0.5).
    #[arg(long, default_value_t = 0.05)]
    secant_drop: f64,
    /// Output folder.
    #[arg(long, default_value = "results/fit-mode2")]
    out: PathBuf,
}

/// `czm-fit fit-mode2`.
pub fn fit_mode2_command(args: &FitMode2Args, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    let mut cfg = match &args.config {
        Some(p) => read_dcb_config(p)?,
        None => toml::from_str::<DcbConfig>(DEFAULT_SPECIMEN).context("embedded default specimen")?,
    };
    let k0_source = if args.k0_ii_from_shear {
        let (e, nu, t) = (args.adhesive_e, args.adhesive_nu, args.adhesive_t);
        anyhow::ensure!(
            e > 0.0 && (0.0..0.5).contains(&nu) && t > 0.0,
            "--k0-ii-from-shear needs --adhesive-e > 0, 0 ≤ --adhesive-nu < 0.5, --adhesive-t > 0 (got {e}, {nu}, {t})"
        );
        cfg.cohesive.k0_ii_n_per_mm3 = Some(e / (2.0 * (1.0 + nu)) / t);
        format!("G/t of the adhesive (E {e}, ν {nu}, t {t})")
    } else if let Some(k) = args.k0_ii {
        cfg.cohesive.k0_ii_n_per_mm3 = Some(k);
        "command line".into()
    } else {
        "config".into()
    };
    let g_source = if let Some(p) = &args.giic_from {
        cfg.cohesive.g_iic_n_per_mm = Some(giic_from_summary(p)?);
        format!("reduce summary {}", p.display())
    } else if let Some(g) = args.giic {
        cfg.cohesive.g_iic_n_per_mm = Some(g);
        "command line".into()
    } else {
        "config".into()
    };
    cfg.validate().context("after the command-line overrides")?;
    let specimens = read_curve_records(&args.exp)?;
    let rec = &specimens
        .first()
        .with_context(|| format!("{}: no records", args.exp.display()))?
        .records;
    let record: Vec<(f64, f64)> = rec.delta1.iter().copied().zip(rec.load1.iter().copied()).collect();
    let opts = Mode2Options {
        tau_bounds: [args.tau_range[0], args.tau_range[1]],
        secant_drop: args.secant_drop,
        ..Mode2Options::default()
    };
    let bar = crate::progress(
        quiet,
        1,
        "mode II fit (building the model, then the τ_II scan and Brent)",
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let model = DcbMode2Forward::from_config(&cfg, Par::default())?;
    let fit = fit_mode2(&model, &record, &opts).with_context(|| format!("{}", args.exp.display()))?;
    let fitted = model.full_curve(fit.tau_ii_mpa)?;
    bar.finish_and_clear();
    let p = model.params();
    let inputs = serde_json::json!({
        "experiment": args.exp.display().to_string(),
        "config": args.config.as_ref().map_or("embedded mode2_a80".to_string(), |c| c.display().to_string()),
        "k0_ii_n_per_mm3": p.k0_ii,
        "k0_ii_source": k0_source,
        "g_iic_n_per_mm": p.g_iic,
        "g_iic_source": g_source,
        "options": opts,
        "seconds": t0.elapsed().as_secs_f64(),
    });
    write_mode2_fit(&args.out, &record, &fit, &fitted, &inputs)?;
    let edge = |v: f64, open: bool, sign: &str| {
        if open {
            format!("{sign}{v:.2} (search bound)")
        } else {
            format!("{v:.2}")
        }
    };
    println!(
        "τ_II = {:.3} MPa, 95 % interval [{}, {}] (K₀_II {:.0} N/mm³, G_IIc {:.4} N/mm): E_f {:.4} over δ₁ ≤ {:.3} mm ({} records, ended by {}); {} runs, {:.1} s",
        fit.tau_ii_mpa,
        edge(fit.interval_95_mpa[0], fit.interval_open[0], "≤ "),
        edge(fit.interval_95_mpa[1], fit.interval_open[1], "≥ "),
        p.k0_ii,
        p.g_iic,
        fit.e_f,
        fit.range.end_delta1_mm,
        fit.range.records,
        fit.range.ended_by,
        fit.evaluations.len(),
        t0.elapsed().as_secs_f64()
    );
    println!("wrote {}", args.out.display());
    Ok(())
}
