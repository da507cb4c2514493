//! The plan of a campaign: one task per independent piece of work, each with its own output
//! folder and a time and memory estimate, and the Slurm array script that runs them.
//!
//! ```text
//! <plan>/tasks.jsonl      one task per line (index, id, specimen, job, inputs, out, estimate)
//! <plan>/plan.json        the campaign's settings (threads, max_parallel, cache, binary)
//! <plan>/submit.sbatch    #SBATCH --array=0-(N−1)%M, --cpus-per-task = threads, the largest estimate
//! <plan>/tasks/<id>/      a task's results (written atomically; task.json last, inside)
//! <plan>/failed/<id>.json why a task failed
//! <plan>/logs/task-<i>.out|err   stdout and stderr of array element i
//! <plan>/tables/          `collect`: the campaign tables and figure
//! ```
use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::manifest::{Job, Manifest, Mode, ModelName};
use super::{write_atomic, CampaignError};
use crate::doe::RunStoreChoice;
use crate::io::read_dcb_config;
use crate::specimen::DcbConfig;

/// The embedded mode I specimen of the fit (`configs/paper_mode1_a50.toml`).
const MODE1_SPECIMEN: &str = include_str!("../../configs/paper_mode1_a50.toml");
/// The embedded mode II specimen of `fit-mode2` (`configs/mode2_a80.toml`).
const MODE2_SPECIMEN: &str = include_str!("../../configs/mode2_a80.toml");

/// Forward runs of one fit at one λ: the designs and the refinement (measured: 100–140 for
/// the shipped records; docs/campaign.md).
pub const RUNS_PER_FIT: f64 = 110.0;
/// Forward runs of a mode II fit: the τ_II scan, Brent's refinement and the interval.
pub const RUNS_PER_MODE2_FIT: f64 = 60.0;

/// What a task does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TaskKind {
    /// A mode I fit at one λ.
    Fit {
        /// λ of Eq. 5.2.
        lambda: f64,
    },
    /// A λ sweep with one run cache.
    Sweep {
        /// The λ values.
        lambdas: Vec<f64>,
    },
    /// The mode II fit of §5.2.
    FitMode2,
}

/// Time and memory a task needs, from its planned discretization.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Forward runs (before any cache hit).
    pub forward_runs: f64,
    /// Wall time on `threads` cores \[s\], with a safety factor of 3 and one minute of start-up.
    pub seconds: f64,
    /// Peak memory \[MiB\]: the model's setup, one run's dense blocks per thread, 256 MiB base.
    pub memory_mib: f64,
}

/// One independent task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    /// Position in the plan (the Slurm array index).
    pub index: usize,
    /// Unique name; the output folder is `tasks/<id>`.
    pub id: String,
    /// The specimen.
    pub specimen: String,
    /// Its pooling group.
    pub material: String,
    /// Its fracture mode.
    pub mode: Mode,
    /// What the task does.
    pub kind: TaskKind,
    /// The record (absolute).
    pub record: PathBuf,
    /// The DCB case (absolute; None: the embedded specimen of the mode).
    pub config: Option<PathBuf>,
    /// Mode I forward model.
    pub model: ModelName,
    /// τ_cr range of a mode I fit (None: the fit's default), τ_II range of a mode II fit
    /// (always given) \[MPa\].
    pub tau_range: Option<[f64; 2]>,
    /// K₀ range of a mode I fit \[N/mm³\] (None: the fit's default).
    pub k0_range: Option<[f64; 2]>,
    /// Displacements n of Eq. 5.2.
    pub n_points: usize,
    /// Output folder, relative to the plan folder.
    pub out: PathBuf,
    /// Time and memory.
    pub estimate: Estimate,
}

/// The campaign-wide part of a plan (`plan.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSettings {
    /// Campaign name.
    pub name: String,
    /// The manifest planned (absolute).
    pub manifest: PathBuf,
    /// Rayon threads of one task.
    pub threads: usize,
    /// Array elements at once.
    pub max_parallel: usize,
    /// The run cache folder the tasks use (None: memory only, `--no-cache`).
    pub cache: Option<PathBuf>,
    /// The czm-fit binary the array calls (`$CZM_FIT` overrides it at submission).
    pub binary: PathBuf,
    /// czm-fit version that planned.
    pub version: String,
}

/// A planned campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The plan folder (absolute).
    pub dir: PathBuf,
    /// Settings.
    pub settings: PlanSettings,
    /// The tasks, index order.
    pub tasks: Vec<Task>,
}

/// The config of a specimen as the fit will read it (validated).
fn config_of(config: Option<&Path>, mode: Mode) -> Result<DcbConfig, CampaignError> {
    match config {
        Some(p) => read_dcb_config(p).map_err(|e| CampaignError::Input(e.to_string())),
        None => {
            let text = if mode == Mode::I {
                MODE1_SPECIMEN
            } else {
                MODE2_SPECIMEN
            };
            toml::from_str(text).map_err(|e| CampaignError::Input(format!("embedded specimen: {e}")))
        }
    }
}

/// (setup, one forward run) \[s\] of `cfg` with `model`, from its planned size (n_i separation
/// unknowns, particles, steps): the condensed model's steps each solve the process zone's
/// dense block, 4e-9 s × n_i² + 3e-4 s per step; its setup 1e-4 s per particle; the beam
/// model 1.5e-6 s per node and step. Fitted to single-core times of the shipped §5.1 config
/// (n_i ≈ 570, 150 steps: 0.22 s per run) and its coarse campaign version (n_i ≈ 290, 40
/// steps: 0.022 s) on this 2-core machine (docs/campaign.md).
fn run_seconds(cfg: &DcbConfig, model: ModelName) -> (f64, f64) {
    let size = cfg.size_estimate();
    let steps = cfg.loading.steps as f64;
    let ni = size.interface_unknowns;
    match model {
        ModelName::Ssph => (1e-4 * size.particles, steps * (4e-9 * ni * ni + 3e-4)),
        ModelName::Beam => (0.0, steps * 1.5e-6 * ni),
    }
}

/// The estimate of a task of `runs` forward runs on `cfg`.
fn estimate(cfg: &DcbConfig, model: ModelName, runs: f64, threads: usize) -> Estimate {
    let (setup, per_run) = run_seconds(cfg, model);
    let size = cfg.size_estimate();
    let (ni, nq) = (size.interface_unknowns, size.traction_unknowns);
    let model_bytes = match model {
        ModelName::Ssph => size.bytes,
        ModelName::Beam => 1e3 * ni,
    };
    let per_thread = 8.0 * (ni * ni + 2.0 * ni * nq);
    let parallel = (threads as f64).min(9.0);
    Estimate {
        forward_runs: runs,
        seconds: 60.0 + 3.0 * (setup + runs * per_run / parallel),
        memory_mib: 256.0 + (model_bytes + threads as f64 * per_thread) / f64::from(1u32 << 20),
    }
}

/// The tasks of `manifest`, their outputs under `tasks/`.
///
/// # Errors
/// [`CampaignError::Input`] for a config that cannot be read, and
/// [`CampaignError::DuplicateOutput`] when two tasks would write one folder.
pub fn tasks_of(manifest: &Manifest) -> Result<Vec<Task>, CampaignError> {
    let c = &manifest.campaign;
    let mut tasks = Vec::new();
    for s in &manifest.specimens {
        let cfg = config_of(s.config.as_deref(), s.mode)
            .map_err(|e| CampaignError::Input(format!("specimen {:?}: {e}", s.name)))?;
        for job in manifest.jobs_of(s) {
            let kinds: Vec<(String, TaskKind, f64)> = match job {
                Job::Fit { lambdas } => lambdas
                    .iter()
                    .map(|&l| {
                        (
                            format!("{}-fit-l{l}", s.name),
                            TaskKind::Fit { lambda: l },
                            RUNS_PER_FIT,
                        )
                    })
                    .collect(),
                Job::Sweep { lambdas } => vec![(
                    format!("{}-sweep", s.name),
                    TaskKind::Sweep {
                        lambdas: lambdas.clone(),
                    },
                    // the λ share the first design (9 runs)
                    RUNS_PER_FIT * lambdas.len() as f64 - 9.0 * (lambdas.len() - 1) as f64,
                )],
                Job::FitMode2 {} => vec![(format!("{}-mode2", s.name), TaskKind::FitMode2, RUNS_PER_MODE2_FIT)],
            };
            for (id, kind, runs) in kinds {
                tasks.push(Task {
                    index: tasks.len(),
                    out: PathBuf::from("tasks").join(&id),
                    id,
                    specimen: s.name.clone(),
                    material: s.material.clone().unwrap_or_else(|| c.name.clone()),
                    mode: s.mode,
                    kind,
                    record: s.record.clone(),
                    config: s.config.clone(),
                    model: c.model,
                    tau_range: s.tau_range.or(if s.mode == Mode::I {
                        c.tau_range
                    } else {
                        Some(c.tau_ii_range)
                    }),
                    k0_range: s.k0_range.or(c.k0_range),
                    n_points: c.n_points,
                    estimate: estimate(&cfg, c.model, runs, c.threads),
                });
            }
        }
    }
    check_outputs(&tasks)?;
    Ok(tasks)
}

/// Every task writes inside the plan's `tasks/` (a relative path without `..`: a hand-edited
/// `tasks.jsonl` cannot send a task's outputs elsewhere), no two tasks write one folder, and
/// none writes inside another's.
///
/// # Errors
/// [`CampaignError::Input`] for a folder outside `tasks/`; [`CampaignError::DuplicateOutput`]
/// naming both tasks.
pub fn check_outputs(tasks: &[Task]) -> Result<(), CampaignError> {
    use std::path::Component;
    let mut seen: HashSet<&Path> = HashSet::new();
    for t in tasks {
        let inside = t.out.starts_with("tasks")
            && t.out.components().count() > 1
            && t.out.components().all(|c| matches!(c, Component::Normal(_)));
        if !inside {
            return Err(CampaignError::Input(format!(
                "task {}: output folder {} is not inside the plan's tasks/ (a plan's tasks.jsonl is written by `campaign plan`)",
                t.id,
                t.out.display()
            )));
        }
        if !seen.insert(&t.out) {
            let first = tasks.iter().find(|u| u.out == t.out).map_or("", |u| u.id.as_str());
            return Err(CampaignError::DuplicateOutput {
                out: t.out.clone(),
                tasks: [first.to_string(), t.id.clone()],
            });
        }
    }
    for t in tasks {
        if let Some(u) = tasks.iter().find(|u| u.index != t.index && t.out.starts_with(&u.out)) {
            return Err(CampaignError::DuplicateOutput {
                out: t.out.clone(),
                tasks: [u.id.clone(), t.id.clone()],
            });
        }
    }
    Ok(())
}

/// Refuses a plan folder `dir` that a plan would spoil: an existing file, a folder that is
/// not a plan (its `plan.json` unreadable as one) but holds one of the [`PLAN_ENTRIES`] (the
/// plan's files would replace the user's), or one that holds an input of the campaign (the
/// manifest, a record, a config), which its tasks' folders could overwrite.
///
/// # Errors
/// [`CampaignError::Input`] naming the folder and what it holds.
fn check_plan_folder(dir: &Path, manifest_path: &Path, tasks: &[Task]) -> Result<(), CampaignError> {
    let inputs: Vec<&Path> = std::iter::once(manifest_path)
        .chain(tasks.iter().map(|t| t.record.as_path()))
        .chain(tasks.iter().filter_map(|t| t.config.as_deref()))
        .collect();
    crate::report::refuse_unsafe_out(dir, &inputs).map_err(|e| CampaignError::Input(e.to_string()))?;
    let shown = dir.display();
    let is_plan = std::fs::read_to_string(dir.join("plan.json"))
        .ok()
        .is_some_and(|t| serde_json::from_str::<PlanSettings>(&t).is_ok());
    match PLAN_ENTRIES.iter().find(|e| dir.join(e).exists()) {
        Some(entry) if !is_plan => Err(CampaignError::Input(format!(
            "--out {shown} holds {entry}, and no campaign plan (no readable plan.json): a plan would replace it; \
             plan into a folder without {}, or an earlier plan's",
            PLAN_ENTRIES.join(", ")
        ))),
        _ => Ok(()),
    }
}

/// The entries a plan and its runs write into the plan folder (`tables/` is `collect`'s
/// output folder, written through [`OutputFolder`](crate::report::OutputFolder), which keeps what it did not write).
const PLAN_ENTRIES: [&str; 6] = ["plan.json", "tasks.jsonl", "submit.sbatch", "logs", "tasks", "failed"];

/// Plans `manifest` (read from `manifest_path`) into `dir`: writes `tasks.jsonl`,
/// `plan.json` and `submit.sbatch` (each atomically), creates `logs/`. A task already done
/// under an earlier plan stays done when its line is unchanged ([`super::task::state`]).
///
/// # Errors
/// The tasks' errors ([`tasks_of`]), a folder that is not a plan's ([`check_plan_folder`]),
/// and [`CampaignError::Io`].
pub fn plan(
    manifest: &Manifest,
    manifest_path: &Path,
    dir: &Path,
    cache: &RunStoreChoice,
    binary: &Path,
) -> Result<Plan, CampaignError> {
    let tasks = tasks_of(manifest)?;
    check_plan_folder(dir, manifest_path, &tasks)?;
    std::fs::create_dir_all(dir.join("logs")).map_err(|e| CampaignError::io(dir, e))?;
    let dir = dir.canonicalize().map_err(|e| CampaignError::io(dir, e))?;
    let c = &manifest.campaign;
    let settings = PlanSettings {
        name: c.name.clone(),
        manifest: manifest_path
            .canonicalize()
            .map_err(|e| CampaignError::io(manifest_path, e))?,
        threads: c.threads,
        max_parallel: c.max_parallel,
        cache: match cache {
            RunStoreChoice::Memory => None,
            RunStoreChoice::Disk { dir, .. } => Some(dir.clone()),
        },
        binary: binary.to_path_buf(),
        version: env!("CARGO_PKG_VERSION").into(),
    };
    let plan = Plan { dir, settings, tasks };
    let mut lines = String::new();
    for t in &plan.tasks {
        lines.push_str(&serde_json::to_string(t).map_err(|e| CampaignError::Input(e.to_string()))?);
        lines.push('\n');
    }
    let json = serde_json::to_string_pretty(&plan.settings).map_err(|e| CampaignError::Input(e.to_string()))?;
    write_atomic(&plan.dir.join("tasks.jsonl"), lines.as_bytes())?;
    write_atomic(&plan.dir.join("plan.json"), json.as_bytes())?;
    write_atomic(&plan.dir.join("submit.sbatch"), sbatch(&plan).as_bytes())?;
    Ok(plan)
}

impl Plan {
    /// Reads the plan in `dir`.
    ///
    /// # Errors
    /// [`CampaignError::NotAPlan`] when `dir` holds no readable plan.
    pub fn read(dir: &Path) -> Result<Self, CampaignError> {
        let not = |why: String| CampaignError::NotAPlan {
            dir: dir.to_path_buf(),
            why,
        };
        let text = |f: &str| std::fs::read_to_string(dir.join(f)).map_err(|e| not(format!("{f}: {e}")));
        let settings: PlanSettings =
            serde_json::from_str(&text("plan.json")?).map_err(|e| not(format!("plan.json: {e}")))?;
        let tasks = text("tasks.jsonl")?
            .lines()
            .enumerate()
            .map(|(i, l)| serde_json::from_str::<Task>(l).map_err(|e| not(format!("tasks.jsonl line {}: {e}", i + 1))))
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(t) = tasks.iter().enumerate().find(|(i, t)| t.index != *i) {
            return Err(not(format!("tasks.jsonl line {} holds index {}", t.0 + 1, t.1.index)));
        }
        check_outputs(&tasks)?;
        let dir = dir.canonicalize().map_err(|e| CampaignError::io(dir, e))?;
        Ok(Self { dir, settings, tasks })
    }

    /// Task `index`.
    ///
    /// # Errors
    /// [`CampaignError::IndexOutOfRange`].
    pub fn task(&self, index: usize) -> Result<&Task, CampaignError> {
        self.tasks.get(index).ok_or(CampaignError::IndexOutOfRange {
            index,
            tasks: self.tasks.len(),
            dir: self.dir.clone(),
        })
    }
}

/// `HH:MM:SS` of `seconds`, rounded up to a minute.
fn slurm_time(seconds: f64) -> String {
    let minutes = (seconds / 60.0).ceil().max(1.0) as u64;
    format!("{:02}:{:02}:00", minutes / 60, minutes % 60)
}

/// The Slurm array script of `plan`: one element per task, `--cpus-per-task` the rayon
/// threads of a task, time and memory the largest task's estimate (one array has one limit;
/// each task's own is in `tasks.jsonl`).
pub fn sbatch(plan: &Plan) -> String {
    let s = &plan.settings;
    let n = plan.tasks.len();
    let max = |f: fn(&Estimate) -> f64| plan.tasks.iter().map(|t| f(&t.estimate)).fold(0.0, f64::max);
    let cache = match &s.cache {
        Some(d) => format!("--cache '{}'", d.display()),
        None => "--no-cache".into(),
    };
    format!(
        "#!/bin/bash\n\
         # czm-fit campaign `{name}`: {n} tasks (written by `czm-fit campaign plan`; submit with\n\
         # `sbatch {dir}/submit.sbatch` or `czm-fit campaign run {dir} --executor slurm`,\n\
         # which submits only the tasks that are not done)\n\
         #SBATCH --job-name=czm-{name}\n\
         #SBATCH --array=0-{last}%{m}\n\
         #SBATCH --cpus-per-task={threads}\n\
         #SBATCH --mem={mem}M\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={dir}/logs/task-%a.out\n\
         #SBATCH --error={dir}/logs/task-%a.err\n\
         export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{threads}}}\"\n\
         exec \"${{CZM_FIT:-{binary}}}\" -q campaign run-task '{dir}' {cache}\n",
        name = s.name,
        dir = plan.dir.display(),
        last = n.saturating_sub(1),
        m = s.max_parallel,
        threads = s.threads,
        mem = max(|e| e.memory_mib).ceil(),
        time = slurm_time(max(|e| e.seconds)),
        binary = s.binary.display(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_times_round_up_to_minutes() {
        assert_eq!(slurm_time(1.0), "00:01:00");
        assert_eq!(slurm_time(61.0), "00:02:00");
        assert_eq!(slurm_time(3600.0 * 25.0), "25:00:00");
    }

    #[test]
    fn a_finer_discretization_takes_longer_and_more_memory() {
        let cfg: DcbConfig = toml::from_str(MODE1_SPECIMEN).unwrap();
        let mut fine = cfg.clone();
        fine.discretization.cohesive *= 0.5;
        fine.discretization.adherend = fine.discretization.adherend.map(|d| 0.5 * d);
        fine.discretization.crack_path_dx = fine.discretization.crack_path_dx.map(|d| 0.5 * d);
        let (a, b) = (
            estimate(&cfg, ModelName::Ssph, 49.0, 2),
            estimate(&fine, ModelName::Ssph, 49.0, 2),
        );
        assert!(b.seconds > a.seconds && b.memory_mib > a.memory_mib, "{a:?} {b:?}");
        let beam = estimate(&cfg, ModelName::Beam, 49.0, 2);
        assert!(beam.seconds < a.seconds && beam.memory_mib < a.memory_mib);
    }
}
