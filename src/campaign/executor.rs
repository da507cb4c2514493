//! Where tasks run: on this machine over rayon, or as a Slurm job array submitted with
//! `sbatch` and watched with `squeue` (the only ways czm-fit talks to Slurm).
use std::process::Command;
use std::time::{Duration, Instant};

use super::plan::{Plan, Task};
use super::task::{run_task, state, TaskRecord, TaskState};
use super::CampaignError;
use crate::doe::RunStoreChoice;
use crate::par::{map_indexed, Par};
use crate::workflow::with_identification_threads;

/// The indices of the tasks of `plan` that are not done (failed or missing).
pub fn pending(plan: &Plan) -> Vec<usize> {
    (plan.tasks.iter())
        .filter(|t| !matches!(state(&plan.dir, t), TaskState::Done(_)))
        .map(|t| t.index)
        .collect()
}

/// What a local run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LocalSummary {
    /// Tasks done before the run (skipped).
    pub skipped: usize,
    /// Tasks run and done.
    pub done: usize,
    /// Tasks run and failed, with their errors.
    pub failed: Vec<String>,
    /// Tasks left to another run of the plan that held them.
    pub busy: usize,
}

/// Runs every task of `plan` that is not done on this machine, `par` over tasks (each task
/// fans out over its design points too: rayon's pool serves both), with the run cache
/// `cache`; `on_done` is called after each task. Faer runs serially for the whole run (the
/// identification thread policy, set once: concurrent tasks share faer's global setting).
pub fn run_local(
    plan: &Plan,
    cache: &RunStoreChoice,
    par: Par,
    on_done: &(dyn Fn(&Task, &Result<TaskRecord, CampaignError>) + Sync),
) -> LocalSummary {
    let todo = pending(plan);
    let results = with_identification_threads(par, || {
        map_indexed(todo.len(), par, |k| {
            let task = &plan.tasks[todo[k]];
            let r = run_task(plan, task.index, cache);
            on_done(task, &r);
            r
        })
    });
    let mut summary = LocalSummary {
        skipped: plan.tasks.len() - todo.len(),
        ..LocalSummary::default()
    };
    for r in results {
        match r {
            Ok(_) => summary.done += 1,
            Err(CampaignError::Busy { .. }) => summary.busy += 1,
            Err(e) => summary.failed.push(e.to_string()),
        }
    }
    summary
}

/// `0-3,5,7-9` of sorted indices.
fn array_list(indices: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        while k + 1 < indices.len() && indices[k + 1] == indices[k] + 1 {
            k += 1;
        }
        parts.push(if indices[k] == start {
            start.to_string()
        } else {
            format!("{start}-{}", indices[k])
        });
        k += 1;
    }
    parts.join(",")
}

/// The output of `program args`, or why it failed.
fn slurm_command(program: &str, args: &[String]) -> Result<String, CampaignError> {
    let out = Command::new(program).args(args).output().map_err(|e| {
        CampaignError::Slurm(format!(
            "cannot run `{program}` ({e}): is Slurm installed and on the PATH?"
        ))
    })?;
    if !out.status.success() {
        return Err(CampaignError::Slurm(format!(
            "`{program} {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Array indices of one submission: Slurm's default `MaxArraySize` is 1001, so a plan of
/// more tasks is submitted in blocks of this many, each with `CZM_FIT_TASK_OFFSET` set to its
/// first task (`run-task` adds it to `SLURM_ARRAY_TASK_ID`).
pub const ARRAY_BLOCK: usize = 1000;

/// Environment variable added to `SLURM_ARRAY_TASK_ID` by `run-task`.
pub const TASK_OFFSET_ENV: &str = "CZM_FIT_TASK_OFFSET";

/// Submits the tasks `indices` (sorted) of `plan` as arrays of `submit.sbatch`
/// (`sbatch --parsable --array=<indices>%M`, one per block of [`ARRAY_BLOCK`] task indices);
/// returns the job ids.
///
/// # Errors
/// [`CampaignError::Slurm`] when there is nothing to submit, or `sbatch` is missing or refuses.
pub fn submit_slurm(plan: &Plan, indices: &[usize]) -> Result<Vec<String>, CampaignError> {
    if indices.is_empty() {
        return Err(CampaignError::Slurm("every task is done: nothing to submit".into()));
    }
    let script = plan.dir.join("submit.sbatch");
    let mut ids = Vec::new();
    for block in indices.chunk_by(|a, b| a / ARRAY_BLOCK == b / ARRAY_BLOCK) {
        let offset = block[0] / ARRAY_BLOCK * ARRAY_BLOCK;
        let local: Vec<usize> = block.iter().map(|i| i - offset).collect();
        let args = vec![
            "--parsable".to_string(),
            format!("--export=ALL,{TASK_OFFSET_ENV}={offset}"),
            format!("--array={}%{}", array_list(&local), plan.settings.max_parallel),
            script.display().to_string(),
        ];
        let out = slurm_command("sbatch", &args)?;
        // `--parsable` prints `jobid` or `jobid;cluster`
        ids.push(out.split(';').next().unwrap_or("").to_string());
    }
    Ok(ids)
}

/// Whether job `id` (any element of its array) is still pending or running (`squeue`).
///
/// # Errors
/// [`CampaignError::Slurm`] when `squeue` cannot run.
pub fn slurm_job_active(id: &str) -> Result<bool, CampaignError> {
    let args = ["-h", "-j", id, "-o", "%i"].map(String::from);
    match slurm_command("squeue", &args) {
        Ok(out) => Ok(!out.is_empty()),
        // a finished job may be purged already: squeue refuses its id
        Err(CampaignError::Slurm(m)) if m.contains("Invalid job id") => Ok(false),
        Err(e) => Err(e),
    }
}

/// Polls `squeue` every `poll` until job `id` has left the queue, at most `timeout`.
///
/// # Errors
/// [`CampaignError::Slurm`] at the timeout (the job is left alone) or when `squeue` fails.
pub fn wait_slurm(id: &str, timeout: Duration, poll: Duration) -> Result<Duration, CampaignError> {
    let t0 = Instant::now();
    while slurm_job_active(id)? {
        if t0.elapsed() > timeout {
            return Err(CampaignError::Slurm(format!(
                "job {id} still queued or running after {:.0} s",
                timeout.as_secs_f64()
            )));
        }
        std::thread::sleep(poll);
    }
    Ok(t0.elapsed())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_compress_runs() {
        assert_eq!(array_list(&[0, 1, 2, 3, 5, 7, 8, 9]), "0-3,5,7-9");
        assert_eq!(array_list(&[4]), "4");
        assert_eq!(array_list(&[]), "");
    }
}
