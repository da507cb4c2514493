//! CLI of the benchmarks that are not a single forward ladder: `bench stress`.
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use czm_fit::bench::stress::{run_case, stress_cases, Expectation};
use czm_fit::cohesive::MixedModeLaw;
use czm_fit::io::read_dcb_config;
use czm_fit::par::Par;
use czm_fit::report::write_stress;
use czm_fit::solver::run;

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

/// `czm-fit bench stress`: every stress case, its outcome against its expectation, a table.
pub fn bench_stress(args: &BenchStressArgs, quiet: bool) -> Result<()> {
    let base = read_dcb_config(&args.config)?;
    let law = MixedModeLaw::new(base.cohesive_params())?;
    let base_curve = run(&base.build(Par::default())?, &law, &base.loading).context("the unperturbed run")?;
    let cases: Vec<_> = stress_cases(&base)
        .into_iter()
        .filter(|c| !(args.fast && c.slow) && (args.only.is_empty() || args.only.iter().any(|n| n == c.name)))
        .collect();
    let bar = crate::progress(quiet, cases.len(), "stress cases");
    let outcomes: Vec<_> = cases
        .iter()
        .map(|c| {
            let o = run_case(c, &base_curve);
            bar.inc(1);
            o
        })
        .collect();
    bar.finish_and_clear();
    println!(
        "{:<8} {:<70} {:>8} {:>10} {:>9} {:>8} {:>8} {:>7}  outcome",
        "case", "what", "ref", "peak [N]", "Δpeak", "E_f", "energy", "t [s]"
    );
    for (c, o) in cases.iter().zip(&outcomes) {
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
    write_stress(&args.out, &outcomes)?;
    let failed = outcomes.iter().filter(|o| !o.passed).count();
    println!(
        "{} of {} cases as expected; wrote {}",
        outcomes.len() - failed,
        outcomes.len(),
        args.out.join("stress.csv").display()
    );
    Ok(())
}
