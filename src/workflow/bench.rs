//! The benchmark jobs (`czm-fit bench …`): run time against error of the forward model on
//! discretization ladders (`forward`, `table5`), the stress tests (`stress`) and the whole
//! identification on every ladder level (`fit`, `sweep`).
//!
//! ```text
//! scaling exponent p:  time ∝ particles^p   (least squares in log–log over the uniform ladder)
//! ```
use std::path::PathBuf;

use super::{with_identification_threads, ParamRange, Progress, WorkflowError};
use crate::bench::identification::{relate_identification, run_identification_ladder, IdentificationRun};
use crate::bench::stress::{run_case, stress_cases, StressCase, StressOutcome};
use crate::bench::{
    dominating, named_ladders, relate_to_finest, run_ladder, scaling_exponent, Family, LadderRun, Level,
};
use crate::cohesive::BilinearLaw;
use crate::doe::{check_lambdas, FitOptions, Region, TargetCurve};
use crate::error::InputError;
use crate::io::{read_dcb_config, read_load_curve};
use crate::par::Par;
use crate::solver::run;
use crate::specimen::DcbConfig;

/// Named ladders of one bench, each with its runs: (`case ladder`, runs).
pub type Ladders = Vec<(String, Vec<LadderRun>)>;

/// How setup and run time scale over a case's uniform ladder.
#[derive(Clone, Debug, PartialEq)]
pub struct Scaling {
    /// The case (config path).
    pub case: String,
    /// Particles of the finest level over those of the coarsest.
    pub particle_factor: f64,
    /// Exponent p of the setup time.
    pub setup: f64,
    /// Exponent p of the run time.
    pub run: f64,
    /// Exponent p of setup + run.
    pub total: f64,
}

/// The forward-model benchmark: ladders and their scaling.
#[derive(Clone, Debug)]
pub struct ForwardBench {
    /// Per case and ladder, errors against the case's finest graded run.
    pub ladders: Ladders,
    /// Per case with a uniform ladder.
    pub scaling: Vec<Scaling>,
}

/// The arguments of `bench forward`.
#[derive(Clone, Debug, PartialEq)]
pub struct ForwardBenchJob {
    /// The cases.
    pub configs: Vec<PathBuf>,
    /// Their independent reference curves, in the same order (one per case).
    pub references: Vec<PathBuf>,
    /// Ladders: `graded` (required: the errors are measured against its finest level),
    /// `uniform`, `beam`.
    pub families: Vec<String>,
}

/// The law of `base` with every strength × 1.2 and stiffness × 0.8: a second design point.
fn other_law(base: &DcbConfig) -> Result<BilinearLaw, WorkflowError> {
    let mut p = base.cohesive_params();
    p.tau_i *= 1.2;
    p.tau_ii *= 1.2;
    p.k0_i *= 0.8;
    p.k0_ii *= 0.8;
    Ok(BilinearLaw::new(p)?)
}

/// Per case, the graded, uniform and beam-model ladders; each level with setup and run
/// times (and a second run with τ × 1.2, K₀ × 0.8 on the same setup), the peak error and E_f
/// against the case's finest graded run and against the reference; the scaling exponents
/// over the uniform ladder. One progress stage, a step per level.
///
/// # Errors
/// A config or reference that cannot be read, one reference per case missing, an unknown
/// ladder, a level that fails (named).
pub fn bench_forward(job: &ForwardBenchJob, progress: &dyn Progress) -> Result<ForwardBench, WorkflowError> {
    let listed = |paths: &[PathBuf]| {
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    InputError::require(
        job.configs.len() == job.references.len(),
        "references",
        "one reference per case, in the order of the configs (--references defaults to the two shipped cases' \
         references: give it with --configs)",
        format!(
            "{} cases ({}), {} references ({})",
            job.configs.len(),
            listed(&job.configs),
            job.references.len(),
            listed(&job.references)
        ),
    )?;
    let families = named_ladders(&job.families)?;
    let levels: usize = families.iter().map(|f| f.1.len()).sum();
    progress.stage("ladder levels", levels * job.configs.len());
    let (mut ladders, mut scaling) = (Vec::new(), Vec::new());
    for (path, reference_path) in job.configs.iter().zip(&job.references) {
        let base = read_dcb_config(path)?;
        let reference = read_load_curve(reference_path)?;
        let law = BilinearLaw::new(base.cohesive_params())?;
        let second = other_law(&base)?;
        let mut case = Vec::new();
        for (name, ladder) in &families {
            let label = format!("{} {name}", path.display());
            let runs = run_ladder(&base, ladder, &law, Some(&second), Some(&reference), &|| {
                progress.tick()
            })
            .map_err(|error| WorkflowError::Ladder {
                case: label.clone(),
                error,
            })?;
            case.push((label, runs));
        }
        let finest = case[0].1.last().map(|r| r.curve.clone()).unwrap_or_default();
        for (_, runs) in &mut case {
            relate_to_finest(runs, &finest);
        }
        if let Some((_, uniform)) = case.iter().find(|l| l.0.ends_with("uniform")) {
            scaling.push(scaling_of(path.display().to_string(), uniform));
        }
        ladders.extend(case);
    }
    Ok(ForwardBench { ladders, scaling })
}

/// Whether a case's shipped default is on its time–error front: Ok(the default's run), or
/// Err(the default's run, the runs that are faster and more accurate).
pub type FrontCheck<'a> = Result<&'a LadderRun, (&'a LadderRun, Vec<&'a LadderRun>)>;

impl ForwardBench {
    /// Per case (the config, every family of its ladders together), whether the run at the
    /// config's own discretization is on the time–error Pareto front ([`dominating`]).
    pub fn default_on_front(&self) -> Vec<(String, FrontCheck<'_>)> {
        let mut cases: Vec<(String, Vec<&LadderRun>)> = Vec::new();
        for (label, runs) in &self.ladders {
            let case = label.rsplit_once(' ').map_or(label.as_str(), |(c, _)| c).to_string();
            match cases.iter_mut().find(|(c, _)| *c == case) {
                Some((_, all)) => all.extend(runs),
                None => cases.push((case, runs.iter().collect())),
            }
        }
        let mut out = Vec::new();
        for (case, all) in &cases {
            for run in all.iter().filter(|r| r.is_config_default) {
                let by: Vec<&LadderRun> = dominating(run, all);
                out.push((case.clone(), if by.is_empty() { Ok(*run) } else { Err((*run, by)) }));
            }
        }
        out
    }
}

/// The scaling exponents of a uniform ladder.
fn scaling_of(case: String, uniform: &[LadderRun]) -> Scaling {
    let particles: Vec<f64> = uniform.iter().map(|r| r.setup.n_particles as f64).collect();
    let phase = |f: &dyn Fn(&LadderRun) -> f64| {
        scaling_exponent(&particles, &uniform.iter().map(f).collect::<Vec<_>>()).unwrap_or(f64::NAN)
    };
    Scaling {
        case,
        particle_factor: particles.last().unwrap_or(&f64::NAN) / particles.first().unwrap_or(&f64::NAN),
        setup: phase(&|r| r.seconds_setup),
        run: phase(&|r| r.seconds_run),
        total: phase(&|r| r.seconds_total()),
    }
}

/// Each case at its config's discretization, then with the crack path and cohesive line
/// halved, then with the adherend halved too: time of a curve from scratch against the peak
/// error vs the finest (the Table 5 cases). One progress stage, a step per level.
///
/// # Errors
/// A config that cannot be read, a level that fails (named).
pub fn bench_table5(configs: &[PathBuf], progress: &dyn Progress) -> Result<Ladders, WorkflowError> {
    progress.stage("Table 5 cases × levels", 3 * configs.len());
    let mut cases = Vec::new();
    for path in configs {
        let base = read_dcb_config(path)?;
        let d = base.discretization;
        let own = Level {
            family: Family::Graded,
            adherend: d.adherend,
            crack_path_dx: d.crack_path_dx.unwrap_or(d.adherend[0]),
            cohesive: d.cohesive,
        };
        let finer = Level {
            crack_path_dx: 0.5 * own.crack_path_dx,
            cohesive: 0.5 * own.cohesive,
            ..own
        };
        let finest = Level {
            adherend: [0.5 * own.adherend[0], 0.5 * own.adherend[1]],
            ..finer
        };
        let law = BilinearLaw::new(base.cohesive_params())?;
        let case = path.display().to_string();
        let runs =
            run_ladder(&base, &[own, finer, finest], &law, None, None, &|| progress.tick()).map_err(|error| {
                WorkflowError::Ladder {
                    case: case.clone(),
                    error,
                }
            })?;
        cases.push((case, runs));
    }
    Ok(cases)
}

/// The stress cases around the config of `config` (all, or without the slow ones, or only
/// those named in `only`), each with its outcome. One progress stage, a step per case.
///
/// # Errors
/// A config that cannot be read, a name in `only` that is no stress case (before any run;
/// the error lists the cases), an unperturbed run that fails.
pub fn bench_stress(
    config: &std::path::Path,
    fast: bool,
    only: &[String],
    progress: &dyn Progress,
) -> Result<Vec<(StressCase, StressOutcome)>, WorkflowError> {
    let base = read_dcb_config(config)?;
    let all = stress_cases(&base);
    let known = || {
        let mut names: Vec<&str> = all.iter().map(|c| c.name).collect();
        names.dedup();
        names.join(", ")
    };
    if let Some(bad) = only.iter().find(|n| !all.iter().any(|c| c.name == n.as_str())) {
        return Err(InputError::Requirement {
            field: "bench stress --only",
            requirement: "names of stress cases",
            value: format!("'{bad}' (the cases: {})", known()),
        }
        .into());
    }
    let law = BilinearLaw::new(base.cohesive_params())?;
    let base_curve = run(&base.build(Par::default())?, &law, &base.loading).map_err(WorkflowError::UnperturbedRun)?;
    let cases: Vec<_> = all
        .into_iter()
        .filter(|c| !(fast && c.slow()) && (only.is_empty() || only.iter().any(|n| n == c.name)))
        .collect();
    progress.stage("stress cases", cases.len());
    Ok(cases
        .into_iter()
        .map(|c| {
            let o = run_case(&c, &base_curve);
            progress.tick();
            (c, o)
        })
        .collect())
}

/// The arguments of `bench fit` and `bench sweep`.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentificationBenchJob {
    /// Experimental curve.
    pub exp: PathBuf,
    /// The specimen.
    pub config: PathBuf,
    /// λ values, each 0 ≤ λ ≤ 1; one value: a plain fit on each level, more: a sweep.
    pub lambdas: Vec<f64>,
    /// Ladders, as for [`ForwardBenchJob::families`].
    pub families: Vec<String>,
    /// τ_cr range \[MPa\] of the first design.
    pub tau_range: ParamRange,
    /// K₀ range \[N/mm³\] of the first design.
    pub k0_range: ParamRange,
}

/// The identification on every level of each ladder, with the parameter differences from
/// the finest graded level's fit. One progress stage, a step per level. Follows
/// [`with_identification_threads`].
///
/// # Errors
/// No λ, or a λ outside [0, 1] (before anything runs), an unreadable config or record, a bad range,
/// an unknown ladder, a level that fails (named).
pub fn bench_identification(
    job: &IdentificationBenchJob,
    progress: &dyn Progress,
) -> Result<Vec<(String, Vec<IdentificationRun>)>, WorkflowError> {
    InputError::require(!job.lambdas.is_empty(), "lambdas", "at least one λ", "none")?;
    check_lambdas(&job.lambdas)?;
    let base = read_dcb_config(&job.config)?;
    let exp = TargetCurve::new(read_load_curve(&job.exp)?).map_err(|error| WorkflowError::Experiment {
        file: job.exp.display().to_string(),
        error,
    })?;
    let opts = FitOptions::new(Region::new(job.tau_range.bounds(), job.k0_range.bounds())?);
    let families = named_ladders(&job.families)?;
    progress.stage("identifications", families.iter().map(|f| f.1.len()).sum());
    with_identification_threads(opts.par, || {
        let mut cases = Vec::new();
        for (family, ladder) in &families {
            let runs = run_identification_ladder(&base, ladder, &exp, &job.lambdas, &opts, &|| progress.tick())
                .map_err(|error| WorkflowError::Identification {
                    ladder: family.to_string(),
                    error,
                })?;
            cases.push((family.to_string(), runs));
        }
        let reference = cases[0].1.last().map(|r| r.optima.clone()).unwrap_or_default();
        for (_, runs) in &mut cases {
            relate_identification(runs, &reference)?;
        }
        Ok(cases)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_without_their_references_are_refused_naming_both_lists() {
        let job = ForwardBenchJob {
            configs: vec![PathBuf::from("a.toml")],
            references: vec![PathBuf::from("ra.csv"), PathBuf::from("rb.csv")],
            families: vec!["graded".into()],
        };
        let e = bench_forward(&job, &crate::workflow::Silent).unwrap_err().to_string();
        assert!(
            e.contains("1 cases (a.toml), 2 references (ra.csv, rb.csv)") && e.contains("--references"),
            "{e}"
        );
    }
}
