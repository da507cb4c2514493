//! `czm-fit reduce`: test-data reduction with corrected beam theory (thin wrapper over
//! `czm_fit::workflow::reduce_files` and `czm_fit::report::write_reduce_outputs`).
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use czm_fit::io::ReduceConfig;
use czm_fit::reduction::GiMethod;
use czm_fit::report::write_reduce_outputs;
use czm_fit::workflow::reduce_files;

/// Reduce DCB test records (Eqs. 3.1–3.4) to Δ, G_Ic/G_IIc, Ψ and the R-curve.
#[derive(Args, Debug)]
pub struct ReduceArgs {
    /// Test record files (CSV): mode I `displacement_mm,load_N,crack_length_mm` or mixed
    /// mode `delta1_mm,delta2_mm,load1_N,load2_N,crack_length_mm`.
    #[arg(long = "exp", required = true, num_args = 1..)]
    pub exp: Vec<PathBuf>,
    /// Specimen config (TOML: width_mm, arm_thickness_mm, modulus_mpa, ...).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder for summary.json, r_curve.csv and the figures.
    #[arg(long)]
    pub out: PathBuf,
    /// Specimen width B [mm] (overrides the config).
    #[arg(long)]
    pub width_mm: Option<f64>,
    /// Arm thickness h [mm] (overrides the config).
    #[arg(long)]
    pub arm_thickness_mm: Option<f64>,
    /// Young's modulus E [MPa] (overrides the config; plane_strain from the config still applies).
    #[arg(long)]
    pub modulus_mpa: Option<f64>,
    /// G_I formula (overrides the config): Eq. 3.2 with the modulus, or the compliance form.
    #[arg(long, value_parser = ["modulus", "compliance"])]
    pub g_i_method: Option<String>,
}

/// Builds the config from the file and flags, reduces, then writes the outputs.
pub fn run(args: &ReduceArgs) -> Result<()> {
    let mut cfg = match &args.config {
        Some(p) => ReduceConfig::from_file(p)?,
        None => match (args.width_mm, args.arm_thickness_mm, args.modulus_mpa) {
            (Some(b), Some(h), Some(e)) => ReduceConfig::new(b, h, e),
            _ => bail!("give --config SPECIMEN.toml, or all of --width-mm, --arm-thickness-mm and --modulus-mpa"),
        },
    };
    if let Some(b) = args.width_mm {
        cfg.width_mm = b;
    }
    if let Some(h) = args.arm_thickness_mm {
        cfg.arm_thickness_mm = h;
    }
    if let Some(e) = args.modulus_mpa {
        cfg.modulus_mpa = e;
    }
    match args.g_i_method.as_deref() {
        Some("modulus") => cfg.g_i_method = GiMethod::Modulus,
        Some("compliance") => cfg.g_i_method = GiMethod::Compliance,
        _ => {}
    }
    cfg.validate().context("specimen (config and flags)")?;
    let run = reduce_files(&args.exp, &cfg)?;
    let written = write_reduce_outputs(&run, &args.out)?;
    for s in &run.summary.specimens {
        println!(
            "{}: {} Δ = {:.3} mm ({}), G plateau = {:.4} N/mm ±{:.1} % over {} records, Ψ {:.1}–{:.1}°",
            s.specimen,
            s.mode,
            s.delta_mm,
            s.delta_r2.map_or("given".to_string(), |r| format!("fit, R² {r:.6}")),
            s.g_plateau_n_per_mm,
            100.0 * s.g_spread_rel,
            s.plateau_points,
            s.psi_deg_range[0],
            s.psi_deg_range[1],
        );
    }
    let used = run.summary.modulus.used_mpa;
    println!("modulus used: {used:.1} MPa");
    for s in &run.summary.specimens {
        // The fitted C^(1/3) slope implies a modulus; far from the one used, Eq. 3.2 and the
        // measured compliance disagree (see docs/reduce.md).
        if let Some(e_app) = s.apparent_modulus_mpa.filter(|e| (e / used - 1.0).abs() > 0.05) {
            eprintln!(
                "warning: {}: the C^(1/3) slope implies E = {e_app:.0} MPa ({:+.1} % from the modulus used); \
                 G_I from Eq. 3.2 may be biased, compare g_i_method = \"compliance\"",
                s.specimen,
                100.0 * (e_app / used - 1.0)
            );
        }
    }
    for w in written {
        println!("wrote {}", w.display());
    }
    Ok(())
}
