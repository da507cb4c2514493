//! `czm-fit campaign plan|run-task|run|status|collect`: many specimens as independent tasks.
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};

use super::common::CacheArgs;
use czm_fit::campaign::{
    self, collect, pending, plan, run_local, run_task, state, submit_slurm, wait_slurm, Manifest, Plan, TaskState,
};
use czm_fit::doe::RunStoreChoice;
use czm_fit::par::Par;

/// The campaign subcommands.
#[derive(Subcommand, Debug)]
pub enum CampaignCommand {
    /// Plan a campaign.toml into a folder: tasks.jsonl, plan.json, submit.sbatch.
    Plan(PlanArgs),
    /// Run one task of a plan (what a Slurm array element calls).
    RunTask(RunTaskArgs),
    /// Run every task that is not done: on this machine, or as a Slurm array.
    Run(RunArgs),
    /// Which tasks are done, failed (with the error) or missing.
    Status(DirArgs),
    /// Merge the task outputs into the campaign tables and figure (<plan>/tables).
    Collect(DirArgs),
}

/// Arguments of `campaign plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// The manifest, e.g. experiments/campaign.toml.
    manifest: PathBuf,
    /// Plan folder (default: the manifest's `campaign.output`).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    cache: CacheArgs,
}

/// Arguments of `campaign run-task`.
#[derive(Args, Debug)]
pub struct RunTaskArgs {
    /// The plan folder.
    dir: PathBuf,
    /// Task index (default: $SLURM_ARRAY_TASK_ID).
    #[arg(long)]
    index: Option<usize>,
    #[command(flatten)]
    cache: CacheArgs,
}

/// Where `campaign run` runs the tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Executor {
    // this machine, rayon over the tasks
    Local,
    // one Slurm array of the tasks that are not done
    Slurm,
}

/// Arguments of `campaign run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The plan folder.
    dir: PathBuf,
    /// local: this machine (rayon over tasks); slurm: sbatch the tasks not done as one array.
    #[arg(long, value_enum, default_value_t = Executor::Local)]
    executor: Executor,
    /// With --executor slurm: wait for the array to leave the queue (polling squeue), at most
    /// this many seconds.
    #[arg(long, value_name = "SECONDS")]
    wait: Option<u64>,
    #[command(flatten)]
    cache: CacheArgs,
}

/// A plan folder.
#[derive(Args, Debug)]
pub struct DirArgs {
    /// The plan folder.
    dir: PathBuf,
}

/// The run cache of a task command: its own flags, else the plan's choice.
fn cache_of(args: &CacheArgs, plan: &Plan) -> RunStoreChoice {
    if args.cache.is_some() || args.no_cache {
        return args.choice();
    }
    match &plan.settings.cache {
        Some(dir) => RunStoreChoice::Disk {
            dir: dir.clone(),
            max_bytes: args.cache_max_mib << 20,
        },
        None => RunStoreChoice::Memory,
    }
}

/// Opens `choice` once, before any task runs: an unusable cache is refused here.
fn check_cache(choice: &RunStoreChoice) -> Result<()> {
    choice.open().map(|_| ()).map_err(Into::into)
}

/// Runs a campaign subcommand.
pub fn run(command: &CampaignCommand) -> Result<()> {
    match command {
        CampaignCommand::Plan(a) => {
            let manifest = Manifest::read(&a.manifest)?;
            let dir = a
                .out
                .clone()
                .or_else(|| manifest.campaign.output.clone())
                .context("no --out DIR and no campaign.output in the manifest")?;
            let choice = a.cache.choice();
            check_cache(&choice)?;
            let binary = std::env::current_exe().context("the path of this czm-fit binary")?;
            let p = plan(&manifest, &a.manifest, &dir, &choice, &binary)?;
            let hours: f64 = p.tasks.iter().map(|t| t.estimate.seconds).sum::<f64>() / 3600.0;
            if p.tasks.len() > campaign::ARRAY_BLOCK {
                println!(
                    "note: {} tasks exceed Slurm's default MaxArraySize (1001): submit with \
                     `czm-fit campaign run DIR --executor slurm`, which splits them into arrays of {}",
                    p.tasks.len(),
                    campaign::ARRAY_BLOCK
                );
            }
            println!(
                "planned {} tasks into {} (estimated {:.2} task-hours on {} threads each); submit with \
                 `sbatch {}/submit.sbatch` or run with `czm-fit campaign run {} --executor local`",
                p.tasks.len(),
                p.dir.display(),
                hours,
                p.settings.threads,
                p.dir.display(),
                p.dir.display()
            );
            Ok(())
        }
        CampaignCommand::RunTask(a) => {
            let p = Plan::read(&a.dir)?;
            let index = match a.index {
                Some(i) => i,
                None => {
                    let element: usize = std::env::var("SLURM_ARRAY_TASK_ID")
                        .ok()
                        .context("give --index I, or run inside a Slurm array (SLURM_ARRAY_TASK_ID)")?
                        .parse()
                        .context("SLURM_ARRAY_TASK_ID is not a task index")?;
                    let offset: usize = match std::env::var(campaign::TASK_OFFSET_ENV) {
                        Ok(v) => v.parse().context("CZM_FIT_TASK_OFFSET is not a task index")?,
                        Err(_) => 0,
                    };
                    element + offset
                }
            };
            p.task(index)?;
            let choice = cache_of(&a.cache, &p);
            check_cache(&choice)?;
            let r = run_task(&p, index, &choice)?;
            let c = r.counts;
            println!(
                "task {index} ({}) done: {:.1} s, {} forward runs, {} memory hits, {} disk hits",
                r.task.id, c.seconds, c.forward_runs, c.memory_hits, c.disk_hits
            );
            Ok(())
        }
        CampaignCommand::Run(a) => {
            let p = Plan::read(&a.dir)?;
            let choice = cache_of(&a.cache, &p);
            check_cache(&choice)?;
            match a.executor {
                Executor::Local => {
                    if let Some(s) = a.wait {
                        bail!("--wait {s} is for --executor slurm: a local run returns when its tasks are done");
                    }
                    let on_done =
                        |t: &campaign::Task, r: &Result<campaign::TaskRecord, campaign::CampaignError>| match r {
                            Ok(r) => println!(
                                "done {} ({:.1} s, {} runs, {} disk hits)",
                                t.id, r.counts.seconds, r.counts.forward_runs, r.counts.disk_hits
                            ),
                            Err(e @ campaign::CampaignError::Busy { .. }) => println!("skipped: {e}"),
                            Err(e) => println!("FAILED {}: {e}", t.id),
                        };
                    let s = run_local(&p, &choice, Par::default(), &on_done);
                    println!(
                        "{} tasks done now, {} done before, {} failed, {} left to another run of the plan",
                        s.done,
                        s.skipped,
                        s.failed.len(),
                        s.busy
                    );
                    if !s.failed.is_empty() {
                        bail!("{} tasks failed: {}", s.failed.len(), s.failed.join("; "));
                    }
                }
                Executor::Slurm => {
                    let todo = pending(&p);
                    let ids = submit_slurm(&p, &todo)?;
                    println!("submitted {} tasks as Slurm job(s) {}", todo.len(), ids.join(", "));
                    if let Some(s) = a.wait {
                        let limit = Duration::from_secs(s);
                        for id in &ids {
                            let took = wait_slurm(id, limit, Duration::from_secs(2))?;
                            println!("job {id} left the queue after {:.0} s", took.as_secs_f64());
                        }
                    }
                }
            }
            Ok(())
        }
        CampaignCommand::Status(a) => {
            let p = Plan::read(&a.dir)?;
            let (mut done, mut failed, mut missing) = (0, 0, 0);
            for t in &p.tasks {
                match state(&p.dir, t) {
                    TaskState::Done(r) => {
                        done += 1;
                        println!("{:>4} {:<40} done ({:.1} s)", t.index, t.id, r.counts.seconds);
                    }
                    TaskState::Failed(e) => {
                        failed += 1;
                        println!("{:>4} {:<40} FAILED: {e}", t.index, t.id);
                    }
                    TaskState::Missing => {
                        missing += 1;
                        println!("{:>4} {:<40} missing", t.index, t.id);
                    }
                }
            }
            println!("{done} done, {failed} failed, {missing} missing of {}", p.tasks.len());
            Ok(())
        }
        CampaignCommand::Collect(a) => {
            let p = Plan::read(&a.dir)?;
            let records = collect(&p)?;
            println!(
                "collected {} tasks into {}",
                records.len(),
                p.dir.join("tables").display()
            );
            Ok(())
        }
    }
}
