//! Campaigns: many specimens, each with its jobs, planned into independent tasks that run on
//! this machine (rayon) or as a Slurm job array, resumable, and collected into campaign
//! tables (docs/campaign.md).
//!
//! ```text
//! campaign.toml ─► Manifest (specimens, jobs) ─► plan: tasks.jsonl, plan.json, submit.sbatch
//!   run-task I  (one array element; SLURM_ARRAY_TASK_ID) ─► tasks/<id>/ (atomic) | failed/<id>.json
//!   run --executor local  (the tasks not done, in parallel)
//!   run --executor slurm  (sbatch --array=<not done>%M submit.sbatch)
//!   status  (done / failed with the error / missing)      collect ─► tables/
//! ```
//! Idempotent: a task that is done (its `task.json` holds the task as planned) is never run
//! again; a killed task leaves no `task.json` (the folder is committed in one rename) and no
//! two tasks write one folder (checked when planning and when reading a plan). Forward runs
//! are shared across tasks, processes and nodes through the persistent run cache
//! ([`crate::doe::RunStore`]). Slurm is reached through `sbatch` and `squeue` only.
use std::path::{Path, PathBuf};

mod collect;
mod executor;
mod manifest;
mod plan;
mod task;

pub use collect::{collect, records, tables};
pub use executor::{
    pending, run_local, slurm_job_active, submit_slurm, wait_slurm, LocalSummary, ARRAY_BLOCK, TASK_OFFSET_ENV,
};
pub use manifest::{CampaignSettings, Job, Manifest, Mode, ModelName, Specimen};
pub use plan::{check_outputs, plan, sbatch, tasks_of, Estimate, Plan, PlanSettings, Task, TaskKind};
pub use task::{run_task, state, ParameterRow, TaskCounts, TaskFailure, TaskRecord, TaskState};

/// Why a campaign command refused or failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CampaignError {
    /// The manifest is unreadable or breaks a requirement.
    #[error("{file}: {message}")]
    Manifest {
        /// The manifest.
        file: PathBuf,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// Another input (a config, the cache) is unusable.
    #[error("{0}")]
    Input(String),
    /// Two tasks would write one folder.
    #[error("tasks {} and {} would both write {}: every task needs its own output folder", .tasks[0], .tasks[1], .out.display())]
    DuplicateOutput {
        /// The folder, relative to the plan.
        out: PathBuf,
        /// The two tasks.
        tasks: [String; 2],
    },
    /// A folder without a readable plan.
    #[error("{} holds no campaign plan ({why}): run `czm-fit campaign plan MANIFEST --out DIR` first", .dir.display())]
    NotAPlan {
        /// The folder.
        dir: PathBuf,
        /// What is missing.
        why: String,
    },
    /// A task index beyond the plan.
    #[error("task index {index} is out of range: {} holds {tasks} tasks (0–{})", .dir.display(), .tasks.saturating_sub(1))]
    IndexOutOfRange {
        /// The index asked for.
        index: usize,
        /// Tasks of the plan.
        tasks: usize,
        /// The plan folder.
        dir: PathBuf,
    },
    /// A task ran and failed.
    #[error("task {id} failed: {error}")]
    Task {
        /// The task.
        id: String,
        /// Its error.
        error: String,
    },
    /// A task whose output folder another run holds (two `campaign run`s of one plan): not
    /// a failure, the other run does it.
    #[error("task {id} is being run by another process: {holder}")]
    Busy {
        /// The task.
        id: String,
        /// The other run's lock, in words.
        holder: String,
    },
    /// `collect` before every task is done.
    #[error("{} is not complete: {}", .dir.display(), .tasks.join("; "))]
    Incomplete {
        /// The plan folder.
        dir: PathBuf,
        /// Each open task with its state.
        tasks: Vec<String>,
    },
    /// A Slurm command failed or timed out.
    #[error("slurm: {0}")]
    Slurm(String),
    /// A file operation.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
}

impl CampaignError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Writes `bytes` to `path` through a temporary name beside it and a rename: a reader sees
/// the old file or the new one, never a part.
///
/// # Errors
/// [`CampaignError::Io`].
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CampaignError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&temp, bytes)
        .and_then(|()| std::fs::rename(&temp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&temp);
            CampaignError::io(path, e)
        })
}
