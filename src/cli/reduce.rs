//! `czm-fit reduce`: test-data reduction with corrected beam theory.
use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, ValueEnum};

use super::common::{open_out, print_receipt, RecordArgs};
use czm_fit::reduction::GiMethod;
use czm_fit::report::write_reduce_outputs;
use czm_fit::workflow::{self, ReduceJob};

/// The G_I formula, as named on the command line ([`GiMethod`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GiMethodArg {
    // GiMethod::Modulus (no doc comment: clap would list the values one per line)
    Modulus,
    // GiMethod::Compliance
    Compliance,
}

/// Reduce DCB test records (Eqs. 3.1–3.4) to Δ, G_Ic/G_IIc, Ψ and the R-curve.
#[derive(Args, Debug)]
pub struct ReduceArgs {
    /// Test record files (CSV): mode I `displacement_mm,load_N,crack_length_mm` or mixed
    /// mode `delta1_mm,delta2_mm,load1_N,load2_N,crack_length_mm`.
    /// Other layouts with --columns (or the config's [record] table; the flags override it).
    #[arg(long = "exp", required = true, num_args = 1..)]
    pub exp: Vec<PathBuf>,
    #[command(flatten)]
    pub record: RecordArgs,
    /// Specimen config (TOML: width_mm, arm_thickness_mm, modulus_mpa, ...), or a DCB config
    /// (its [specimen], the beam modulus of its arms, its [record] table).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder for summary.json, r_curve.csv and the figures.
    #[arg(long)]
    pub out: PathBuf,
    /// Specimen width B \[mm\] (overrides the config).
    #[arg(long, required_unless_present = "config", allow_hyphen_values = true)]
    pub width_mm: Option<f64>,
    /// Arm thickness h \[mm\] (overrides the config).
    #[arg(long, required_unless_present = "config", allow_hyphen_values = true)]
    pub arm_thickness_mm: Option<f64>,
    /// Young's modulus E \[MPa\] (overrides the config; plane_strain from the config still applies).
    #[arg(long, required_unless_present = "config", allow_hyphen_values = true)]
    pub modulus_mpa: Option<f64>,
    /// G_I formula (overrides the config): Eq. 3.2 with the modulus, or the compliance form.
    #[arg(long, value_enum)]
    pub g_i_method: Option<GiMethodArg>,
    /// Reduce even a record whose compliance is outside 0.4–6 times the specimen's beam
    /// theory (units, or another specimen): the error becomes a warning.
    #[arg(long)]
    pub skip_plausibility: bool,
}

/// Reduces, writes the outputs, prints one line per specimen.
pub fn run(args: &ReduceArgs) -> Result<()> {
    let job = ReduceJob {
        files: args.exp.clone(),
        config: args.config.clone(),
        width_mm: args.width_mm,
        arm_thickness_mm: args.arm_thickness_mm,
        modulus_mpa: args.modulus_mpa,
        g_i_method: args.g_i_method.map(|m| match m {
            GiMethodArg::Modulus => GiMethod::Modulus,
            GiMethodArg::Compliance => GiMethod::Compliance,
        }),
        format: args.record.format(),
        cleaning: args.record.cleaning(),
        skip_plausibility: args.skip_plausibility,
    };
    let inputs: Vec<&Path> = args
        .exp
        .iter()
        .map(PathBuf::as_path)
        .chain(args.config.as_deref())
        .collect();
    let folder = open_out(&args.out, "reduce", &inputs)?;
    let run = workflow::reduce(&job)?;
    let written = write_reduce_outputs(&run, folder.path())?;
    let written: Vec<PathBuf> = written.iter().map(|w| folder.shown(w)).collect();
    folder.commit()?;
    for s in &run.summary.specimens {
        if let Some(receipt) = &s.record_cleaning {
            print_receipt(receipt);
        }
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
        if let Some(i) = &s.initiation {
            let offset = i.offset_5pct.map_or(String::new(), |o| {
                format!(
                    "; 5 %/Max ({:?}) G = {:.4} N/mm at F {:.2} N",
                    o.which, o.point.g_n_per_mm, o.point.load_n
                )
            });
            println!(
                "  initiation: first growth (VIS) G = {:.4} N/mm at a = {:.2} mm{offset}; plateau/initiation {:.2}",
                i.first_growth.g_n_per_mm,
                i.first_growth.crack_length_mm,
                s.g_plateau_n_per_mm / i.first_growth.g_n_per_mm
            );
        }
    }
    println!("modulus used: {:.1} MPa", run.summary.modulus.used_mpa);
    for w in (run.record_warnings.iter().cloned())
        .chain(run.delta_warnings())
        .chain(run.modulus_warnings())
    {
        eprintln!("warning: {w}");
    }
    for (specimen, why) in run.implausible() {
        eprintln!("warning: {specimen}: plausibility (skipped): {why}");
    }
    for w in written {
        println!("wrote {}", w.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::Cli;

    #[test]
    fn without_a_config_the_three_values_are_required() {
        let base = ["czm-fit", "reduce", "--out", "o", "--exp", "a.csv"];
        let e = Cli::try_parse_from(base.iter().chain(&["--width-mm", "25", "--arm-thickness-mm", "10"]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--modulus-mpa"), "{e}");
        assert!(Cli::try_parse_from(base.iter().chain(&["--config", "c.toml"])).is_ok());
    }
}
