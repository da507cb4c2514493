//! `czm-fit calibrate`: the adherend modulus, or an effective a₀, from a record's initial
//! compliance.
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::common::{open_out, print_receipt, print_warnings, stem, PlausibilityArgs, RecordArgs};
use super::fit::ModelArg;
use czm_fit::analysis::CalibrationTarget;
use czm_fit::report::write_calibration;
use czm_fit::workflow::{self, CalibrateJob};

/// Arguments of `czm-fit calibrate`.
#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// The record (opening and load; crack lengths enable the C^(1/3) check).
    #[arg(long)]
    exp: PathBuf,
    /// The DCB case (TOML) whose model is calibrated, e.g. configs/hartlen_dcb06_isotropic.toml.
    #[arg(long)]
    config: PathBuf,
    /// What to calibrate: modulus (adherend E) or crack-length (an effective a₀).
    #[arg(long, default_value = "modulus", value_name = "modulus|crack-length")]
    calibrate: CalibrationTarget,
    /// Forward model of the elastic runs (use the fit's).
    #[arg(long, value_enum, default_value_t = ModelArg::Ssph)]
    model: ModelArg,
    /// K₀ of the elastic runs \[N/mm³\] (default: the config's).
    #[arg(long, allow_hyphen_values = true)]
    k0: Option<f64>,
    /// Load window of the initial line: fractions LOW,HIGH of the peak load [default: the
    /// steepest toe line's window when the toe is `steepest` (--toe or the config's
    /// `[record]`), else 0.1,0.3].
    #[arg(long, value_delimiter = ',', num_args = 1)]
    window: Option<Vec<f64>>,
    /// How the record is read and cleaned.
    #[command(flatten)]
    record: RecordArgs,
    #[command(flatten)]
    plausibility: PlausibilityArgs,
    /// Output folder [default: results/calibrate/<record stem>].
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `czm-fit calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<()> {
    let window = match args.window.as_deref() {
        None => None,
        Some(&[low, high]) => Some([low, high]),
        Some(other) => anyhow::bail!("--window: two fractions of the peak load LOW,HIGH (got {other:?})"),
    };
    let job = CalibrateJob {
        window,
        exp: args.exp.clone(),
        format: args.record.format(),
        cleaning: args.record.cleaning(),
        config: args.config.clone(),
        target: args.calibrate,
        model: args.model.into(),
        k0: args.k0,
        skip_plausibility: args.plausibility.skip_plausibility,
    };
    let out = (args.out.clone()).unwrap_or_else(|| PathBuf::from("results/calibrate").join(stem(&args.exp)));
    let folder = open_out(&out, "calibrate", &[&args.exp, &args.config])?;
    let run = workflow::calibrate(&job)?;
    write_calibration(folder.path(), &run)?;
    folder.commit()?;
    print_receipt(&run.record_cleaning);
    let (c, l) = (&run.calibration, &run.line);
    println!(
        "initial line: C = {:.5e} mm/N, δ₀ = {:.4} mm, R² = {:.5} over {} rows ({:.2}–{:.2} N)",
        l.compliance_mm_per_n, l.intercept_mm, l.r2, l.rows, l.load_window_n[0], l.load_window_n[1]
    );
    println!(
        "{} = {:.6} {} (config {} {}): model compliance {:.5e} mm/N ({:+.2e} from the record) after {} elastic runs; \
         at the config's value {:.5e} mm/N ({:+.1} %)",
        c.field,
        c.calibrated,
        c.target.unit(),
        c.nominal,
        c.target.unit(),
        c.calibrated_compliance_mm_per_n,
        c.calibrated_compliance_mm_per_n / c.record_compliance_mm_per_n - 1.0,
        c.steps.len(),
        c.nominal_compliance_mm_per_n,
        100.0 * (c.nominal_compliance_mm_per_n / c.record_compliance_mm_per_n - 1.0)
    );
    match &run.cbt {
        Ok(cbt) => println!(
            "C^(1/3) against a: E_app = {:.0} MPa, Δ = {:.2} mm, R² = {:.4}",
            cbt.implied_modulus_mpa, cbt.delta_mm, cbt.r2
        ),
        Err(why) => println!("C^(1/3) check skipped: {why}"),
    }
    print_warnings(&run.warnings);
    println!("wrote {} (calibrated.toml is the config to fit with)", out.display());
    Ok(())
}
