//! `czm-fit fit-mode2`: the mode II identification (§5.2, Fig. 11).
use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;

use super::common::{open_out, print_receipt, print_warnings, with_progress, PlausibilityArgs, RecordArgs};
use czm_fit::report::{write_mode2_fit, FitChecks};
use czm_fit::workflow::{self, GiicSource, K0iiSource, Mode2Job, ParamRange};

/// Arguments of `czm-fit fit-mode2`.
#[derive(Args, Debug)]
pub struct FitMode2Args {
    /// Mode II record: delta1_mm,delta2_mm,load1_N,load2_N, or as --columns maps it
    /// (delta1=…,delta2=…,load1=…,load2=…); top-arm δ₁ and F₁ are fitted.
    #[arg(long)]
    exp: PathBuf,
    #[command(flatten)]
    record: RecordArgs,
    #[command(flatten)]
    plausibility: PlausibilityArgs,
    /// DCB case with specimen.ratio_r = −1 (default: configs/mode2_a80.toml, embedded).
    #[arg(long)]
    config: Option<PathBuf>,
    /// K₀_II \[N/mm³\] instead of the config's (the paper's 1105 by default).
    #[arg(long, conflicts_with = "k0_ii_from_shear", allow_hyphen_values = true)]
    k0_ii: Option<f64>,
    /// K₀_II = G_adhesive/t = E/(2(1+ν))/t from --adhesive-e, --adhesive-nu, --adhesive-t.
    #[arg(long)]
    k0_ii_from_shear: bool,
    /// Adhesive Young's modulus for --k0-ii-from-shear \[MPa\].
    #[arg(long, default_value_t = 3000.0, allow_hyphen_values = true)]
    adhesive_e: f64,
    /// Adhesive Poisson's ratio for --k0-ii-from-shear.
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    adhesive_nu: f64,
    /// Adhesive thickness for --k0-ii-from-shear \[mm\].
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    adhesive_t: f64,
    /// G_IIc \[N/mm\] instead of the config's.
    #[arg(long, conflicts_with = "giic_from", allow_hyphen_values = true)]
    giic: Option<f64>,
    /// G_IIc from a `czm-fit reduce` summary.json (pooled mode II plateau).
    #[arg(long)]
    giic_from: Option<PathBuf>,
    /// Search interval of τ_II \[MPa\], as LOW,HIGH.
    #[arg(long, value_name = "LOW,HIGH", default_value = "10,80", allow_hyphen_values = true)]
    tau_range: ParamRange,
    /// Secant-stiffness drop that ends the nearly linear part (0 < drop < 0.5).
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    secant_drop: f64,
    /// Output folder.
    #[arg(long, default_value = "results/fit-mode2")]
    out: PathBuf,
}

impl FitMode2Args {
    /// The job of these arguments.
    fn job(&self) -> Mode2Job {
        let k0_ii = match (self.k0_ii_from_shear, self.k0_ii) {
            (true, _) => K0iiSource::Shear {
                e_mpa: self.adhesive_e,
                nu: self.adhesive_nu,
                t_mm: self.adhesive_t,
            },
            (false, Some(k)) => K0iiSource::Given(k),
            (false, None) => K0iiSource::Config,
        };
        let giic = match (&self.giic_from, self.giic) {
            (Some(p), _) => GiicSource::Summary(p.clone()),
            (None, Some(g)) => GiicSource::Given(g),
            (None, None) => GiicSource::Config,
        };
        Mode2Job {
            exp: self.exp.clone(),
            format: self.record.format(),
            cleaning: self.record.cleaning(),
            config: self.config.clone(),
            k0_ii,
            giic,
            tau_range: self.tau_range,
            secant_drop: self.secant_drop,
            skip_plausibility: self.plausibility.skip_plausibility,
        }
    }
}

/// `czm-fit fit-mode2`.
pub fn fit_mode2_command(args: &FitMode2Args, quiet: bool) -> Result<()> {
    let inputs: Vec<&Path> = [
        Some(args.exp.as_path()),
        args.config.as_deref(),
        args.giic_from.as_deref(),
    ]
    .into_iter()
    .flatten()
    .collect();
    let folder = open_out(&args.out, "fit-mode2", &inputs)?;
    let run = with_progress(quiet, |p| workflow::fit_mode2(&args.job(), p))?;
    let checks = FitChecks::of_mode2(&run);
    write_mode2_fit(folder.path(), &run.record, &checks, &run.fit, &run.fitted, &run.inputs)?;
    folder.commit()?;
    print_receipt(&run.record_cleaning);
    print_warnings(&run.warnings);
    let fit = &run.fit;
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
        run.k0_ii,
        run.g_iic,
        fit.e_f,
        fit.range.end_delta1_mm,
        fit.range.records,
        fit.range.ended_by,
        fit.evaluations.len(),
        run.seconds
    );
    println!("wrote {}", args.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use crate::cli::{Cli, Command};

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(["czm-fit", "fit-mode2", "--exp", "m2.csv"].iter().chain(args))
    }

    #[test]
    fn the_tau_range_of_its_help_parses_and_bad_ranges_are_refused() {
        let Some(Command::FitMode2(a)) = parse(&["--tau-range", "10,80"]).unwrap().command else {
            panic!("not fit-mode2");
        };
        assert_eq!(a.tau_range.bounds(), [10.0, 80.0]);
        for bad in ["10", "10,20,30"] {
            let e = parse(&["--tau-range", bad]).unwrap_err().to_string();
            assert!(e.contains("--tau-range") && e.contains("two numbers"), "{e}");
        }
    }

    #[test]
    fn the_sources_of_k0_ii_and_giic_follow_the_flags() {
        use czm_fit::workflow::{GiicSource, K0iiSource};
        let Some(Command::FitMode2(a)) = parse(&["--k0-ii", "900", "--giic", "1.5"]).unwrap().command else {
            panic!("not fit-mode2");
        };
        let job = a.job();
        assert_eq!(
            (job.k0_ii, job.giic),
            (K0iiSource::Given(900.0), GiicSource::Given(1.5))
        );
        assert!(parse(&["--k0-ii", "900", "--k0-ii-from-shear"]).is_err());
    }
}
