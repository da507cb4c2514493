//! One task: the workflow job it names, its outputs written atomically, and its state.
//!
//! ```text
//! run_task ─► OutputFolder::begin(tasks/<id>)  (lock: one writer per task; a killed run's staging removed)
//!          ─► workflow::fit | sweep | fit_mode2 ─► report::write_* into the staging folder
//!          ─► task.json (the task, its results, its cache counts) ─► commit (one rename)
//!          └─ on failure: failed/<id>.json (atomic), nothing in tasks/<id>
//! state:  done    tasks/<id>/task.json holds this very task
//!         failed  failed/<id>.json (and not done)
//!         missing otherwise (never run, killed, or planned differently since)
//! ```
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::manifest::ModelName;
use super::plan::{Plan, Task, TaskKind};
use super::{write_atomic, CampaignError};
use crate::doe::RunStoreChoice;
use crate::report::{write_fit, write_mode2_fit, write_sweep, FitChecks, OutputError, OutputFolder};
use crate::workflow::{self, FitJob, ForwardKind, GiicSource, K0iiSource, Mode2Job, ParamRange, Silent, WorkflowError};

/// One fitted parameter of a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterRow {
    /// The fitted law parameter's name (`tau_i`, `k0_i`, … of `refined.parameters`) or `tau_ii_mpa`.
    pub parameter: String,
    /// λ of a mode I fit (None for mode II).
    pub lambda: Option<f64>,
    /// The fitted value.
    pub value: f64,
    /// Its 95 % profile interval, where the fit gives one (None: not computed); a side the
    /// record does not bound (an open side, at the search bound) is None.
    pub interval_95: Option<[Option<f64>; 2]>,
    /// The estimate lies outside the ranges the fit was given (mode I: `extrapolated` of
    /// fit.json).
    #[serde(default)]
    pub extrapolated: bool,
    /// E_f of the fit.
    pub e_f: f64,
    /// E_p of the fit (None for mode II, which fits E_f alone).
    pub e_p: Option<f64>,
}

/// The run cache's work for a task.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TaskCounts {
    /// Forward runs computed.
    pub forward_runs: usize,
    /// Requests answered from memory.
    pub memory_hits: usize,
    /// Requests answered from the persistent store.
    pub disk_hits: usize,
    /// Wall time of the task \[s\].
    pub seconds: f64,
}

/// `task.json`: what a finished task leaves for `collect` and `status`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    /// The task as planned.
    pub task: Task,
    /// Its fitted parameters.
    pub rows: Vec<ParameterRow>,
    /// Cache counts and time.
    pub counts: TaskCounts,
}

/// `failed/<id>.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskFailure {
    /// The task's id.
    pub id: String,
    /// Its error.
    pub error: String,
}

/// A task's state.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskState {
    /// Done: its record.
    Done(Box<TaskRecord>),
    /// Failed, with the error (and not done since).
    Failed(String),
    /// Not run, killed, or planned differently since it ran.
    Missing,
}

/// The record file of a task.
fn record_path(dir: &Path, task: &Task) -> PathBuf {
    dir.join(&task.out).join("task.json")
}

/// The failure file of a task.
fn failure_path(dir: &Path, task: &Task) -> PathBuf {
    dir.join("failed").join(format!("{}.json", task.id))
}

/// The state of `task` of the plan in `dir`.
pub fn state(dir: &Path, task: &Task) -> TaskState {
    let done = std::fs::read_to_string(record_path(dir, task))
        .ok()
        .and_then(|s| serde_json::from_str::<TaskRecord>(&s).ok())
        .filter(|r| r.task == *task);
    if let Some(r) = done {
        return TaskState::Done(Box::new(r));
    }
    match std::fs::read_to_string(failure_path(dir, task))
        .ok()
        .and_then(|s| serde_json::from_str::<TaskFailure>(&s).ok())
    {
        Some(f) => TaskState::Failed(f.error),
        None => TaskState::Missing,
    }
}

/// Runs task `index` of `plan` with the run cache `cache` (skipped when it is done already):
/// its outputs land in `tasks/<id>` in one rename, `task.json` among them; a failure is
/// recorded in `failed/<id>.json` and returned.
///
/// # Errors
/// [`CampaignError::IndexOutOfRange`] before anything runs; [`CampaignError::Busy`] when
/// another run holds the task's folder (nothing recorded); [`CampaignError::Task`] with the
/// task's error.
pub fn run_task(plan: &Plan, index: usize, cache: &RunStoreChoice) -> Result<TaskRecord, CampaignError> {
    let task = plan.task(index)?;
    if let TaskState::Done(r) = state(&plan.dir, task) {
        return Ok(*r);
    }
    let failed = |error: String| {
        let f = TaskFailure {
            id: task.id.clone(),
            error: error.clone(),
        };
        let json = serde_json::to_string_pretty(&f).unwrap_or_default();
        let _ = std::fs::create_dir_all(plan.dir.join("failed"));
        let _ = write_atomic(&failure_path(&plan.dir, task), json.as_bytes());
        CampaignError::Task {
            id: task.id.clone(),
            error,
        }
    };
    let t0 = Instant::now();
    let out = plan.dir.join(&task.out);
    let inputs: Vec<&Path> = [Some(task.record.as_path()), task.config.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    let folder = OutputFolder::begin(&out, "campaign task", &inputs).map_err(|e| match e {
        // another run of the plan holds the task: its state is that run's, not a failure
        e @ OutputError::Locked { .. } => CampaignError::Busy {
            id: task.id.clone(),
            holder: e.to_string(),
        },
        e => failed(e.to_string()),
    })?;
    let (rows, mut counts) = execute(task, cache, folder.path()).map_err(|e| failed(e.to_string()))?;
    counts.seconds = t0.elapsed().as_secs_f64();
    let record = TaskRecord {
        task: task.clone(),
        rows,
        counts,
    };
    let json = serde_json::to_string_pretty(&record).map_err(|e| failed(e.to_string()))?;
    std::fs::write(folder.path().join("task.json"), json).map_err(|e| failed(e.to_string()))?;
    folder.commit().map_err(|e| failed(e.to_string()))?;
    let _ = std::fs::remove_file(failure_path(&plan.dir, task));
    Ok(record)
}

/// The error of a task's job, outputs included.
#[derive(Debug, thiserror::Error)]
enum JobError {
    #[error(transparent)]
    Workflow(#[from] WorkflowError),
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
}

/// Runs the job of `task` and writes its outputs into `dir`; its parameter rows and counts.
fn execute(task: &Task, cache: &RunStoreChoice, dir: &Path) -> Result<(Vec<ParameterRow>, TaskCounts), JobError> {
    let range = |[lo, hi]: [f64; 2]| ParamRange::new(lo, hi);
    let fit_job = || FitJob {
        config: task.config.clone(),
        tau_range: task.tau_range.map(range),
        k0_range: task.k0_range.map(range),
        n_points: task.n_points,
        cache: cache.clone(),
        ..FitJob::new(
            task.record.clone(),
            match task.model {
                ModelName::Ssph => ForwardKind::Ssph,
                ModelName::Beam => ForwardKind::Beam,
            },
        )
    };
    let mode1_rows = |r: &crate::doe::FitResult| {
        let o = &r.refined;
        (o.params.pairs())
            .map(|(p, v)| ParameterRow {
                parameter: p.into(),
                lambda: Some(r.lambda),
                value: v,
                interval_95: (r.uncertainty.as_ref())
                    .and_then(|u| u.parameters.get(p))
                    .map(|u| u.profile_95),
                extrapolated: r.extrapolated,
                e_f: o.e_f,
                e_p: Some(o.e_p),
            })
            .collect::<Vec<_>>()
    };
    match &task.kind {
        TaskKind::Fit { lambda } => {
            let run = workflow::fit(
                &FitJob {
                    lambda: *lambda,
                    ..fit_job()
                },
                &Silent,
            )?;
            let checks = FitChecks::of_fit(&run);
            write_fit(
                dir,
                &run.exp,
                &run.exp_label,
                &checks,
                &run.result,
                &run.fitted,
                &run.inputs,
            )?;
            let r = &run.result;
            let counts = TaskCounts {
                forward_runs: r.forward_runs,
                memory_hits: r.cache_hits,
                disk_hits: r.cache_disk_hits,
                seconds: 0.0,
            };
            Ok((mode1_rows(r), counts))
        }
        TaskKind::Sweep { lambdas } => {
            let run = workflow::sweep(&fit_job(), lambdas, &Silent)?;
            write_sweep(dir, &run.exp, &run.exp_label, &run.results, &run.curves)?;
            for (k, (r, c)) in run.results.iter().zip(&run.curves).enumerate() {
                let checks = FitChecks::of_sweep(&run, k);
                write_fit(
                    &dir.join(format!("l{}", r.lambda)),
                    &run.exp,
                    &run.exp_label,
                    &checks,
                    r,
                    c,
                    &run.inputs,
                )?;
            }
            let counts = TaskCounts {
                forward_runs: run.forward_runs,
                memory_hits: run.cache_hits,
                disk_hits: run.cache_disk_hits,
                seconds: 0.0,
            };
            Ok((run.results.iter().flat_map(mode1_rows).collect(), counts))
        }
        TaskKind::FitMode2 => {
            let job = Mode2Job {
                exp: task.record.clone(),
                format: Default::default(),
                cleaning: Default::default(),
                config: task.config.clone(),
                k0_ii: K0iiSource::Config,
                giic: GiicSource::Config,
                tau_range: range(task.tau_range.unwrap_or_else(super::manifest::default_tau_ii_range)),
                secant_drop: 0.05,
                skip_plausibility: false,
            };
            let run = workflow::fit_mode2(&job, &Silent)?;
            let checks = FitChecks::of_mode2(&run);
            write_mode2_fit(dir, &run.record, &checks, &run.fit, &run.fitted, &run.inputs)?;
            let f = &run.fit;
            let row = ParameterRow {
                parameter: "tau_ii_mpa".into(),
                lambda: None,
                value: f.tau_ii_mpa,
                interval_95: Some([0, 1].map(|k| (!f.interval_open[k]).then_some(f.interval_95_mpa[k]))),
                extrapolated: false,
                e_f: f.e_f,
                e_p: None,
            };
            let counts = TaskCounts {
                forward_runs: f.evaluations.len(),
                ..TaskCounts::default()
            };
            Ok((vec![row], counts))
        }
    }
}
