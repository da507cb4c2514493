//! Stress tests of numerical stability: one DCB case pushed to the ends of every numerical
//! and physical parameter. Each case either gives a curve close to its reference run or
//! stops with an error that says what to change; a NaN, a silent wrong curve or an
//! unexpected error is a failure.
//!
//! References: for a numerical parameter (jitter, load steps, penalty, support radius) the
//! unperturbed case at the same discretization, whose answer it must not change; for a
//! physical one (K₀, τ_cr, a₀) the same physical case on the finest level of the standard
//! ladder ([`super::standard_ladder`]), so that the check is of the discretization's
//! robustness, not of physics.
use std::time::Instant;

use serde::Serialize;

use super::standard_ladder;
use crate::cohesive::{BilinearLaw, CohesiveError};
use crate::error::BulkError;
use crate::par::Par;
use crate::solver::{relative_load_misfit, run, Curve, RunError, ENERGY_TOLERANCE};
use crate::specimen::DcbConfig;

/// Peak tolerance of a numerical perturbation against the unperturbed run: about three
/// times the peak error of the previous default discretization (2:1 particles) against the
/// finest level (0.3 %); kept on the square default, whose own error is smaller, so that the
/// bar of robustness stays that of the forward model's earlier accuracy.
pub const NUMERICAL_PEAK_TOLERANCE: f64 = 0.01;
/// E_f (Eq. 5.2) tolerance of a numerical perturbation: three times the previous default
/// level's E_f against the independent reference (0.0038; the square default's is 0.0008).
pub const NUMERICAL_E_F_TOLERANCE: f64 = 0.012;
/// Peak tolerance of a physical perturbation at the default discretization against the
/// same case on the finest level.
pub const PHYSICAL_PEAK_TOLERANCE: f64 = 0.015;

/// What a case must do.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Expectation {
    /// A curve within the tolerances of its reference run.
    Close {
        /// Relative peak-load difference.
        peak: f64,
        /// E_f against the reference curve.
        e_f: f64,
    },
    /// An error whose message contains this text.
    Fails(&'static str),
}

/// Which run a case is compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Reference {
    /// The unperturbed case.
    Base,
    /// The same case on the finest ladder level.
    Finest,
}

/// One stress case.
#[derive(Clone, Debug)]
pub struct StressCase {
    /// Short name.
    pub name: &'static str,
    /// What was changed.
    pub what: String,
    /// The perturbed config.
    pub config: DcbConfig,
    /// What it is compared with.
    pub reference: Reference,
    /// What it must do.
    pub expectation: Expectation,
}

impl StressCase {
    /// Whether it takes more than a few seconds (a finest-level reference run; an
    /// `#[ignore]`d test).
    pub fn slow(&self) -> bool {
        self.reference == Reference::Finest
    }
}

/// The cases around `base` (the paper specimen, `configs/paper_mode1_a50.toml`).
pub fn stress_cases(base: &DcbConfig) -> Vec<StressCase> {
    let numerical = Expectation::Close {
        peak: NUMERICAL_PEAK_TOLERANCE,
        e_f: NUMERICAL_E_F_TOLERANCE,
    };
    let physical = Expectation::Close {
        peak: PHYSICAL_PEAK_TOLERANCE,
        e_f: f64::INFINITY,
    };
    let mut cases = Vec::new();
    let mut add = |name, what: String, edit: &dyn Fn(&mut DcbConfig), reference, expectation: &Expectation| {
        let mut config = base.clone();
        edit(&mut config);
        cases.push(StressCase {
            name,
            what,
            config,
            reference,
            expectation: expectation.clone(),
        });
    };
    // the MLPG system of a random cloud loses the error cancellation of regular grids (docs/limitations.md,
    // MMS). On the square default grid 25 % stays within the numerical tolerance (+0.48 %, E_f 0.0056;
    // the previous 2:1 grid failed the energy balance there) and 40 % stops Newton, whose message
    // names the regular grid
    for (j, expect) in [
        (0.1, numerical.clone()),
        (0.25, numerical.clone()),
        (0.4, Expectation::Fails("regular particle grid")),
    ] {
        add(
            "jitter",
            format!("particles moved by up to {:.0} % of the spacing", 100.0 * j),
            &|c| c.discretization.jitter = j,
            Reference::Base,
            &expect,
        );
    }
    add(
        "K0",
        "K₀ = 1e2 N/mm³ (τ²/K₀ > 2G_c: no bilinear law)".into(),
        &|c| c.cohesive.k0_n_per_mm3 = 1e2,
        Reference::Base,
        &Expectation::Fails("valid bilinear law"),
    );
    for k0 in [1e3, 1e4, 1e5, 1e6] {
        add(
            "K0",
            format!("K₀ = {k0:.0e} N/mm³"),
            &|c| c.cohesive.k0_n_per_mm3 = k0,
            Reference::Finest,
            &physical,
        );
    }
    for (tau, expect) in [
        (1.0, physical.clone()),
        (5.0, physical.clone()),
        (20.0, physical.clone()),
        (60.0, Expectation::Fails("path_following")),
    ] {
        add(
            "tau",
            format!("τ_cr = {tau} MPa (K₀ = 1e4 so that the law exists up to 96 MPa)"),
            &|c| {
                c.cohesive.tau_mpa = tau;
                c.cohesive.k0_n_per_mm3 = 1e4;
            },
            if expect == physical {
                Reference::Finest
            } else {
                Reference::Base
            },
            &expect,
        );
    }
    add(
        "tau",
        "τ_cr = 60 MPa, K₀ = 1e4, path following (the load drops suddenly)".into(),
        &|c| {
            c.cohesive.tau_mpa = 60.0;
            c.cohesive.k0_n_per_mm3 = 1e4;
            c.loading.path_following = true;
        },
        Reference::Finest,
        &physical,
    );
    add(
        "tau",
        "τ_cr = 60 MPa with K₀ = 2940 (above √(2G_cK₀) = 52 MPa)".into(),
        &|c| c.cohesive.tau_mpa = 60.0,
        Reference::Base,
        &Expectation::Fails("valid bilinear law"),
    );
    for (steps, expect) in [
        (10usize, Expectation::Fails("energy balance")),
        (30, numerical.clone()),
        (1500, numerical.clone()),
    ] {
        add(
            "steps",
            format!("{steps} load steps instead of {}", base.loading.steps),
            &|c| c.loading.steps = steps,
            Reference::Base,
            &expect,
        );
    }
    for penalty in [1e2, 1e3, 1e5, 1e6] {
        add(
            "penalty",
            format!("penalty factor α = {penalty:.0e} (default 1e4)"),
            &|c| c.numerics.get_or_insert_with(Default::default).penalty_factor = penalty,
            Reference::Base,
            &numerical,
        );
    }
    // small supports: too few or collinear neighbours at the edges; large ones: the
    // interface Newton stalls (docs/stress.md)
    for (kappa, expect) in [
        (1.5, Expectation::Fails("support factor")),
        (2.0, Expectation::Fails("support factor")),
        (3.5, numerical.clone()),
        (4.0, Expectation::Fails("support_factor ≤ 3.5")),
        (6.0, Expectation::Fails("support_factor ≤ 3.5")),
    ] {
        add(
            "support",
            format!("support-radius factor κ = {kappa} (allowed 1.5–6, default 2.5)"),
            &|c| c.numerics.get_or_insert_with(Default::default).approx.support_factor = kappa,
            Reference::Base,
            &expect,
        );
    }
    let h = base.specimen.arm_thickness_mm;
    let a_base = base.specimen.crack_length_mm;
    for a0 in [h, 200.0] {
        add(
            "a0",
            format!("pre-crack a₀ = {a0} mm (default {a_base})"),
            &|c| {
                // the opening at which the crack grows scales with a² (beam theory)
                let scale = ((a0 + 0.67 * h) / (a_base + 0.67 * h)).powi(2);
                c.specimen.crack_length_mm = a0;
                c.loading.max_opening_mm *= scale;
            },
            Reference::Finest,
            &physical,
        );
    }
    add(
        "dxc",
        "separation nodes every 12 mm over the crack path (process zone ≈ 17 mm)".into(),
        &|c| {
            c.discretization.cohesive_nodes = Some(12.0);
            c.discretization.cohesive_coarse = Some(12.0);
        },
        Reference::Base,
        &Expectation::Fails("process zone"),
    );
    cases
}

/// What a case did.
#[derive(Clone, Debug, Serialize)]
pub struct StressOutcome {
    /// Case name.
    pub name: &'static str,
    /// What was changed.
    pub what: String,
    /// Its reference.
    pub reference: Reference,
    /// Peak load \[N\] (NaN on error).
    pub peak_load_n: f64,
    /// Relative peak difference against the reference run.
    pub peak_difference: f64,
    /// E_f against the reference run.
    pub e_f: f64,
    /// Energy-balance error.
    pub energy_balance_error: f64,
    /// The error message, if the run stopped.
    pub error: Option<String>,
    /// Conditioning warning of the setup, if any.
    pub warning: Option<String>,
    /// Wall seconds (case run, without the reference).
    pub seconds: f64,
    /// Whether it did what [`StressCase::expectation`] asks.
    pub passed: bool,
}

/// Why a stress case produced no curve.
#[derive(Debug, thiserror::Error)]
enum CaseError {
    /// The setup (config validation, basis, assembly) refused it.
    #[error(transparent)]
    Build(#[from] BulkError),
    /// The law is not a bilinear law.
    #[error("cohesive: {0}")]
    Law(#[from] CohesiveError),
    /// The run stopped.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// The curve of `cfg` and its setup's conditioning warning; the build validates the config
/// first, so a bad law is reported by its field.
fn curve_of(cfg: &DcbConfig) -> Result<(Curve, Option<String>), CaseError> {
    let model = cfg.build(Par::default())?;
    let law = BilinearLaw::new(cfg.cohesive_params())?;
    let curve = run(&model, &law, &cfg.loading)?;
    Ok((curve, model.stats().conditioning_warning()))
}

/// Runs `case`; `base_curve` is the unperturbed run (the [`Reference::Base`] reference).
pub fn run_case(case: &StressCase, base_curve: &Curve) -> StressOutcome {
    let t0 = Instant::now();
    let result = curve_of(&case.config);
    let seconds = t0.elapsed().as_secs_f64();
    let mut out = StressOutcome {
        name: case.name,
        what: case.what.clone(),
        reference: case.reference,
        peak_load_n: f64::NAN,
        peak_difference: f64::NAN,
        e_f: f64::NAN,
        energy_balance_error: f64::NAN,
        error: None,
        warning: None,
        seconds,
        passed: false,
    };
    let (curve, warning) = match result {
        Ok(r) => r,
        Err(e) => {
            let e = e.to_string();
            out.passed = matches!(case.expectation, Expectation::Fails(says) if e.contains(says));
            out.error = Some(e);
            return out;
        }
    };
    let finest;
    let reference = match case.reference {
        Reference::Base => base_curve,
        Reference::Finest => {
            let ladder = standard_ladder();
            let level = ladder[ladder.len() - 1];
            finest = match curve_of(&level.apply(&case.config)) {
                Ok((c, _)) => c,
                Err(e) => {
                    out.error = Some(format!("reference run: {e}"));
                    return out;
                }
            };
            &finest
        }
    };
    let peak = curve.peak().map_or(f64::NAN, |p| p.load_n);
    out.peak_load_n = peak;
    out.energy_balance_error = curve.energy_balance_error();
    out.warning = warning;
    out.peak_difference = peak / reference.peak().map_or(f64::NAN, |p| p.load_n) - 1.0;
    let pts: Vec<(f64, f64)> = reference.points.iter().map(|p| (p.opening_mm, p.load_n)).collect();
    out.e_f = relative_load_misfit(&pts, &curve, 200).unwrap_or(f64::NAN);
    let finite = curve
        .points
        .iter()
        .all(|p| p.load_n.is_finite() && p.opening_mm.is_finite());
    out.passed = finite
        && out.energy_balance_error <= ENERGY_TOLERANCE
        && match case.expectation {
            Expectation::Close { peak, e_f } => {
                out.peak_difference.abs() <= peak && (e_f.is_infinite() || out.e_f <= e_f)
            }
            Expectation::Fails(_) => false,
        };
    out
}
