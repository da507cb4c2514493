//! The campaign tables: every task's parameters, pooled per material, and a figure.
//!
//! ```text
//! specimens.csv  specimen, material, mode, task, parameter, λ, value, 95 % interval (an
//!                empty side: the record does not bound it), extrapolated, E_f, E_p
//! materials.csv  material, parameter, λ, n, mean, sd (n − 1), cv, min, max, extrapolated
//!                (pooled over the material's specimens; a specimen fitted at one λ by a
//!                 fit task and a sweep counts once per task; extrapolated: how many of
//!                 the n lie outside their fit's ranges)
//! tasks.csv      task, kind, seconds, forward runs, memory hits, disk hits (timings: not
//!                deterministic, unlike the two tables above)
//! parameters.png τ_cr against K₀ (log) of every mode I fit, one panel per material, one series per λ
//!                (and per λ the extrapolated fits apart)
//! ```
//! Numbers are written in Rust's shortest round-trip form: two campaigns with the same
//! results write the same bytes.
use std::collections::BTreeMap;

use super::plan::Plan;
use super::task::{state, TaskRecord, TaskState};
use super::CampaignError;
use crate::plot::{save_panels, Chart, Scale, Series, Style};
use crate::report::OutputFolder;

/// A number or an empty cell.
fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v}"))
}

/// The records of every task of `plan`, in index order.
///
/// # Errors
/// [`CampaignError::Incomplete`] listing the tasks that are not done.
pub fn records(plan: &Plan) -> Result<Vec<TaskRecord>, CampaignError> {
    let mut done = Vec::new();
    let mut open = Vec::new();
    for t in &plan.tasks {
        match state(&plan.dir, t) {
            TaskState::Done(r) => done.push(*r),
            TaskState::Failed(e) => open.push(format!("{} failed: {e}", t.id)),
            TaskState::Missing => open.push(format!("{} missing", t.id)),
        }
    }
    if open.is_empty() {
        Ok(done)
    } else {
        Err(CampaignError::Incomplete {
            dir: plan.dir.clone(),
            tasks: open,
        })
    }
}

/// A pool of `materials.csv`: material, parameter and λ (its bits; None for mode II).
type PoolKey = (String, String, Option<u64>);

/// The tables of `records` (`specimens.csv`, `materials.csv`, `tasks.csv`).
pub fn tables(records: &[TaskRecord]) -> [String; 3] {
    let mut specimens = String::from(
        "specimen,material,mode,task,parameter,lambda,value,interval_95_low,interval_95_high,extrapolated,e_f,e_p\n",
    );
    let mut tasks = String::from("task,kind,seconds,forward_runs,memory_hits,disk_hits\n");
    // pool → (value, extrapolated); BTreeMap: a fixed order
    let mut pooled: BTreeMap<PoolKey, Vec<(f64, bool)>> = BTreeMap::new();
    for r in records {
        let t = &r.task;
        for row in &r.rows {
            specimens.push_str(&format!(
                "{},{},{:?},{},{},{},{},{},{},{},{},{}\n",
                t.specimen,
                t.material,
                t.mode,
                t.id,
                row.parameter,
                cell(row.lambda),
                row.value,
                cell(row.interval_95.and_then(|i| i[0])),
                cell(row.interval_95.and_then(|i| i[1])),
                row.extrapolated,
                row.e_f,
                cell(row.e_p),
            ));
            pooled
                .entry((t.material.clone(), row.parameter.clone(), row.lambda.map(f64::to_bits)))
                .or_default()
                .push((row.value, row.extrapolated));
        }
        let c = r.counts;
        let kind = serde_json::to_value(&t.kind)
            .ok()
            .and_then(|v| v.get("kind").and_then(|k| k.as_str().map(String::from)))
            .unwrap_or_default();
        tasks.push_str(&format!(
            "{},{kind},{:.3},{},{},{}\n",
            t.id, c.seconds, c.forward_runs, c.memory_hits, c.disk_hits
        ));
    }
    let mut materials = String::from("material,parameter,lambda,n,mean,sd,cv,min,max,extrapolated\n");
    for ((material, parameter, lambda), rows) in &pooled {
        let v: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let extrapolated = rows.iter().filter(|r| r.1).count();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = if v.len() > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            f64::NAN
        };
        let (min, max) = (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        materials.push_str(&format!(
            "{material},{parameter},{},{},{mean},{},{},{min},{max},{extrapolated}\n",
            cell(lambda.map(f64::from_bits)),
            v.len(),
            cell(sd.is_finite().then_some(sd)),
            cell(sd.is_finite().then_some(sd / mean)),
        ));
    }
    [specimens, materials, tasks]
}

/// τ_cr against K₀ (a log axis: fits of one material spread over decades of K₀) of every
/// mode I fit: one panel per material, one series per λ and a second one for the fits that
/// extrapolate (an optimum outside its last design, whose value the record does not hold).
fn charts(records: &[TaskRecord]) -> Vec<Chart> {
    // material → (λ's bits, extrapolated) → (τ_cr, K₀) of its fits
    type ByLambda = BTreeMap<(u64, bool), Vec<(f64, f64)>>;
    let mut series: BTreeMap<String, ByLambda> = BTreeMap::new();
    for r in records {
        let rows = &r.rows;
        for tau in rows.iter().filter(|x| x.parameter == crate::doe::TAU_I) {
            let k0 = rows
                .iter()
                .find(|x| x.parameter == crate::doe::K0_I && x.lambda == tau.lambda);
            if let (Some(k0), Some(l)) = (k0, tau.lambda) {
                series
                    .entry(r.task.material.clone())
                    .or_default()
                    .entry((l.to_bits(), tau.extrapolated || k0.extrapolated))
                    .or_default()
                    .push((tau.value, k0.value));
            }
        }
    }
    series
        .into_iter()
        .map(|(material, by_lambda)| {
            let mut c = Chart::new(
                format!("{material}: fitted (τ_cr, K₀) per specimen"),
                "τ_cr [MPa]",
                "K₀ [N/mm³]",
            )
            .scales(Scale::Linear, Scale::Log);
            for ((l, extrapolated), points) in by_lambda {
                c = c.with(Series::new(
                    format!(
                        "λ = {}{}",
                        f64::from_bits(l),
                        if extrapolated { ", extrapolated" } else { "" }
                    ),
                    points,
                    Style::Markers,
                ));
            }
            c
        })
        .collect()
}

/// Writes the tables and the figure of `plan` into `<plan>/tables` (one atomic commit);
/// returns the records.
///
/// # Errors
/// [`CampaignError::Incomplete`] before anything is written when a task is not done;
/// [`CampaignError::Input`] for a folder or file that cannot be written.
pub fn collect(plan: &Plan) -> Result<Vec<TaskRecord>, CampaignError> {
    let records = records(plan)?;
    let out = plan.dir.join("tables");
    let folder = OutputFolder::begin(&out, "campaign collect", &[]).map_err(|e| CampaignError::Input(e.to_string()))?;
    let [specimens, materials, tasks] = tables(&records);
    for (name, text) in [
        ("specimens.csv", specimens),
        ("materials.csv", materials),
        ("tasks.csv", tasks),
    ] {
        std::fs::write(folder.path().join(name), text).map_err(|e| CampaignError::io(&out.join(name), e))?;
    }
    let panels = charts(&records);
    if !panels.is_empty() {
        let height = 450 * panels.len() as u32;
        save_panels(&panels, &folder.path().join("parameters.png"), (900, height))
            .map_err(|e| CampaignError::Input(e.to_string()))?;
    }
    folder.commit().map_err(|e| CampaignError::Input(e.to_string()))?;
    Ok(records)
}
