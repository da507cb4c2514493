//! Campaigns (`czm-fit campaign`): bad manifests and plans refused before any run, the
//! Slurm script, a local campaign killed in the middle and resumed (its tables equal an
//! uninterrupted run's bit for bit), and — where `sbatch` reaches a running controller —
//! the same campaign as a Slurm array, equal to the local tables.
//!
//! Every test plans into its own folder under the system's temp dir, with its own run cache.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("czm-fit-campaign-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn czm_fit(args: &[&str], cache: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        .args(args)
        .env("CZM_FIT_CACHE", cache)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A fast campaign: beam model on the coarse §5.1 config, n = 20, `specimens` copies of the shipped mode I record and
/// the reference curve, each fitted at two λ (two tasks per specimen).
fn manifest(dir: &Path, specimens: usize) -> PathBuf {
    let mut m = String::from(
        "[campaign]\nname = \"test\"\nmodel = \"beam\"\nthreads = 1\nmax_parallel = 2\nn_points = 20\n\
         jobs = [{ kind = \"fit\", lambdas = [0.25, 0.75] }]\n",
    );
    for k in 0..specimens {
        let record = if k % 2 == 0 {
            "experiments/mode1.csv"
        } else {
            "experiments/paper_mode1_a50_reference.csv"
        };
        m.push_str(&format!(
            "\n[[specimen]]\nname = \"s{k}\"\nrecord = \"{}\"\nconfig = \"{}\"\nmode = \"I\"\nmaterial = \"m{}\"\n",
            repo(record).display(),
            repo("configs/campaign_a50_coarse.toml").display(),
            k % 2
        ));
    }
    let path = dir.join("campaign.toml");
    std::fs::write(&path, m).unwrap();
    path
}

/// `czm-fit campaign plan MANIFEST --out OUT`.
fn plan_into(manifest: &Path, out: &Path, cache: &Path) -> Output {
    czm_fit(
        &[
            "campaign",
            "plan",
            &manifest.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
        cache,
    )
}

fn plan(dir: &Path, manifest: &Path, cache: &Path) -> PathBuf {
    let out = dir.join("plan");
    let o = plan_into(manifest, &out, cache);
    assert!(o.status.success(), "{}", text(&o));
    out
}

/// Every refusal happens before a task runs and names what is wrong.
#[test]
fn bad_input_is_refused_before_any_run() {
    let dir = scratch("bad");
    let cache = dir.join("cache");
    // a manifest naming a missing record
    let m = dir.join("missing.toml");
    std::fs::write(
        &m,
        "[campaign]\nname = \"x\"\njobs = [{ kind = \"fit\", lambdas = [0.5] }]\n\
         [[specimen]]\nname = \"a\"\nrecord = \"nowhere.csv\"\nmode = \"I\"\n",
    )
    .unwrap();
    let out = dir.join("plan-missing");
    let o = plan_into(&m, &out, &cache);
    assert!(!o.status.success());
    assert!(text(&o).contains("nowhere.csv does not exist"), "{}", text(&o));
    assert!(!out.exists(), "a refused plan writes nothing");
    // a folder of the user's that is no plan, and one that holds the campaign's manifest
    let good = manifest(&dir, 1);
    let mine = dir.join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("plan.json"), "{\"mine\": 1}").unwrap();
    for (out, says) in [
        (mine.clone(), "holds plan.json, and no campaign plan"),
        (dir.clone(), "holds the input"),
        (good.clone(), "is an existing file"),
    ] {
        let o = plan_into(&good, &out, &cache);
        assert!(!o.status.success() && text(&o).contains(says), "{}", text(&o));
    }
    assert_eq!(
        std::fs::read_to_string(mine.join("plan.json")).unwrap(),
        "{\"mine\": 1}"
    );
    assert!(!dir.join("tasks.jsonl").exists() && !mine.join("tasks.jsonl").exists());
    // duplicate task outputs: the same λ listed by two jobs
    let d = dir.join("duplicate.toml");
    std::fs::write(
        &d,
        format!(
            "[campaign]\nname = \"x\"\n[[specimen]]\nname = \"a\"\nrecord = \"{}\"\nmode = \"I\"\n\
             jobs = [{{ kind = \"fit\", lambdas = [0.5] }}, {{ kind = \"fit\", lambdas = [0.5, 1.0] }}]\n",
            repo("experiments/mode1.csv").display()
        ),
    )
    .unwrap();
    let out = dir.join("plan-duplicate");
    let o = plan_into(&d, &out, &cache);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("a-fit-l0.5 and a-fit-l0.5 would both write tasks/a-fit-l0.5"),
        "{}",
        text(&o)
    );
    assert!(!out.exists());
    // a good plan, then an index beyond it and an unusable cache
    let good = plan(&dir, &manifest(&dir, 1), &cache);
    let o = czm_fit(
        &["campaign", "run-task", &good.display().to_string(), "--index", "7"],
        &cache,
    );
    assert!(!o.status.success());
    assert!(
        text(&o).contains("task index 7 is out of range") && text(&o).contains("holds 2 tasks (0–1)"),
        "{}",
        text(&o)
    );
    let o = Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        .args(["campaign", "run-task", &good.display().to_string()])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(text(&o).contains("give --index I"), "{}", text(&o));
    std::fs::write(dir.join("file"), "").unwrap();
    let bad_cache = dir.join("file/cache");
    let o = czm_fit(
        &[
            "campaign",
            "run",
            &good.display().to_string(),
            "--cache",
            &bad_cache.display().to_string(),
        ],
        &cache,
    );
    assert!(!o.status.success());
    assert!(text(&o).contains("--no-cache"), "{}", text(&o));
    assert!(!good.join("tasks").exists(), "no task ran");
    let o = czm_fit(&["campaign", "collect", &good.display().to_string()], &cache);
    assert!(
        text(&o).contains("is not complete") && text(&o).contains("s0-fit-l0.25 missing"),
        "{}",
        text(&o)
    );
    let o = czm_fit(&["campaign", "status", &dir.display().to_string()], &cache);
    assert!(text(&o).contains("holds no campaign plan"), "{}", text(&o));
}

/// The Slurm script: one array element per task, at most max_parallel at once, the task's
/// threads as --cpus-per-task, a log per element, the plan's run-task line.
#[test]
fn the_plan_writes_a_slurm_array() {
    let dir = scratch("sbatch");
    let cache = dir.join("cache");
    let p = plan(&dir, &manifest(&dir, 3), &cache);
    let script = std::fs::read_to_string(p.join("submit.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-5%2",
        "#SBATCH --cpus-per-task=1",
        "logs/task-%a.out",
        "logs/task-%a.err",
        "export RAYON_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"",
        "campaign run-task",
    ] {
        assert!(script.contains(line), "{line} missing from\n{script}");
    }
    assert!(script.contains(&format!("--cache '{}'", cache.display())), "{script}");
    let tasks = std::fs::read_to_string(p.join("tasks.jsonl")).unwrap();
    assert_eq!(tasks.lines().count(), 6);
    for line in tasks.lines() {
        let t: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(t["estimate"]["seconds"].as_f64().unwrap() >= 60.0);
        assert!(t["estimate"]["memory_mib"].as_f64().unwrap() >= 256.0);
    }
}

/// Runs the local executor on `p` to the end.
fn run_local(p: &Path, cache: &Path) -> String {
    let o = czm_fit(
        &["campaign", "run", &p.display().to_string(), "--executor", "local"],
        cache,
    );
    assert!(o.status.success(), "{}", text(&o));
    text(&o)
}

/// The deterministic tables of a collected plan.
fn tables(p: &Path, cache: &Path) -> [Vec<u8>; 2] {
    let o = czm_fit(&["campaign", "collect", &p.display().to_string()], cache);
    assert!(o.status.success(), "{}", text(&o));
    ["specimens.csv", "materials.csv"].map(|f| std::fs::read(p.join("tables").join(f)).unwrap())
}

/// Task folders with a `task.json` (not the hidden staging folders of running tasks).
fn done_tasks(p: &Path) -> usize {
    let visible = |e: &std::fs::DirEntry| !e.file_name().to_string_lossy().starts_with('.');
    std::fs::read_dir(p.join("tasks"))
        .map(|d| {
            d.flatten()
                .filter(|e| visible(e) && e.path().join("task.json").is_file())
                .count()
        })
        .unwrap_or(0)
}

/// A local campaign killed (SIGKILL) after some tasks are done and resumed runs only the
/// rest; its tables equal those of an uninterrupted campaign (another plan folder, another
/// cache) bit for bit.
#[test]
fn a_killed_campaign_resumes_to_the_same_tables() {
    let dir = scratch("resume");
    let (cache_a, cache_b) = (dir.join("cache-a"), dir.join("cache-b"));
    let m = manifest(&dir, 6);
    let killed = plan(&dir, &m, &cache_a);
    let mut child = Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        .args(["campaign", "run", &killed.display().to_string(), "--executor", "local"])
        .env("CZM_FIT_CACHE", &cache_a)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while done_tasks(&killed) < 2 && t0.elapsed() < Duration::from_secs(240) {
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = done_tasks(&killed);
    assert!((2..12).contains(&before), "killed with {before} of 12 tasks done");
    let status = czm_fit(&["campaign", "status", &killed.display().to_string()], &cache_a);
    assert!(
        text(&status).contains(&format!("{before} done, 0 failed")),
        "{}",
        text(&status)
    );
    let resumed = run_local(&killed, &cache_a);
    assert!(
        resumed.contains(&format!("{} tasks done now, {before} done before", 12 - before)),
        "{resumed}"
    );
    // a second run finds nothing to do
    assert!(run_local(&killed, &cache_a).contains("0 tasks done now, 12 done before"));
    let dir_b = dir.join("uninterrupted");
    std::fs::create_dir_all(&dir_b).unwrap();
    let whole = plan(&dir_b, &m, &cache_b);
    run_local(&whole, &cache_b);
    let (a, b) = (tables(&killed, &cache_a), tables(&whole, &cache_b));
    assert_eq!(String::from_utf8_lossy(&a[0]), String::from_utf8_lossy(&b[0]));
    assert_eq!(a, b, "specimens.csv and materials.csv bit for bit");
    assert_eq!(String::from_utf8_lossy(&a[0]).lines().count(), 1 + 12 * 2);
}

/// The same small campaign as a Slurm array (submitted with sbatch, polled with squeue, at
/// most 10 minutes) and on the local executor: identical tables. Skipped without `sbatch`
/// or without a controller that answers (`scripts/slurm_up.sh` starts one).
#[test]
fn a_slurm_array_gives_the_local_tables() {
    let answers = Command::new("squeue").arg("-h").output().map(|o| o.status.success());
    match answers {
        Err(_) => return eprintln!("skipped: sbatch/squeue are not on the PATH"),
        Ok(false) => return eprintln!("skipped: squeue finds no Slurm controller (start one: scripts/slurm_up.sh)"),
        Ok(true) => {}
    }
    let t0 = Instant::now();
    let dir = scratch("slurm");
    let m = manifest(&dir, 2);
    let (cache_s, cache_l) = (dir.join("cache-slurm"), dir.join("cache-local"));
    let on_slurm = plan(&dir, &m, &cache_s);
    let o = czm_fit(
        &[
            "campaign",
            "run",
            &on_slurm.display().to_string(),
            "--executor",
            "slurm",
            "--wait",
            "600",
        ],
        &cache_s,
    );
    assert!(o.status.success(), "{}", text(&o));
    let status = czm_fit(&["campaign", "status", &on_slurm.display().to_string()], &cache_s);
    assert!(
        text(&status).contains("4 done, 0 failed, 0 missing"),
        "{}",
        text(&status)
    );
    let slurm_seconds = t0.elapsed().as_secs_f64();
    let dir_l = dir.join("local");
    std::fs::create_dir_all(&dir_l).unwrap();
    let local = plan(&dir_l, &m, &cache_l);
    run_local(&local, &cache_l);
    assert_eq!(tables(&on_slurm, &cache_s), tables(&local, &cache_l));
    eprintln!("slurm campaign of 4 tasks: {slurm_seconds:.1} s from submission to done");
}

/// A task whose folder another run of the plan holds (two `campaign run`s at once) is left to
/// that run: `run_task` says so, and records no failure (it wrote `failed/<id>.json`, and
/// both runs ended "tasks failed").
#[test]
fn a_task_another_run_holds_is_left_to_it_not_failed() {
    let dir = scratch("busy");
    let cache = dir.join("cache");
    let p = czm_fit::campaign::Plan::read(&plan(&dir, &manifest(&dir, 1), &cache)).unwrap();
    let task = &p.tasks[0];
    let held = czm_fit::report::OutputFolder::begin(&p.dir.join(&task.out), "campaign task", &[]).unwrap();
    let e = czm_fit::campaign::run_task(&p, 0, &czm_fit::doe::RunStoreChoice::Memory).unwrap_err();
    assert!(
        matches!(e, czm_fit::campaign::CampaignError::Busy { .. }) && e.to_string().contains("another process"),
        "{e}"
    );
    assert!(!p.dir.join("failed").exists(), "no failure recorded");
    drop(held);
}

/// A hand-edited `tasks.jsonl` whose task writes outside the plan's `tasks/` is refused when
/// the plan is read (its outputs went to `../../escape`).
#[test]
fn a_plan_whose_task_writes_outside_its_folder_is_refused() {
    let dir = scratch("escape");
    let cache = dir.join("cache");
    let out = plan(&dir, &manifest(&dir, 1), &cache);
    let lines = std::fs::read_to_string(out.join("tasks.jsonl")).unwrap();
    let first = lines.lines().next().unwrap();
    let task: serde_json::Value = serde_json::from_str(first).unwrap();
    let escaped = first.replace(&format!("\"out\":{}", task["out"]), "\"out\":\"../../escape\"");
    assert_ne!(escaped, first, "the out field was replaced");
    std::fs::write(out.join("tasks.jsonl"), lines.replacen(first, &escaped, 1)).unwrap();
    let e = czm_fit::campaign::Plan::read(&out).unwrap_err().to_string();
    assert!(
        e.contains("../../escape") && e.contains("not inside the plan's tasks/"),
        "{e}"
    );
}
