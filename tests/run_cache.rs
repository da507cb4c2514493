//! The persistent run cache (`doe::RunStore`): a golden key, the key's sensitivity to every
//! input of a curve and to nothing else, bit-exact round trips through a second cache,
//! corrupt and truncated entries, concurrent writers (threads and processes), eviction, an
//! unusable cache folder, and a λ sweep that a rerun answers from disk.
//!
//! Every test writes into its own folder under the system's temp dir, never the user's cache.
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::{Duration, SystemTime};

use czm_fit::doe::{
    canonical_model, hex_digest, run_key, ForwardModel, ModeIForward, ParamVector, RunCache, RunStore, RunStoreChoice,
    STORE_FORMAT,
};
use czm_fit::specimen::DcbConfig;
use czm_fit::workflow::{sweep, FitJob, ForwardKind, Silent};

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("czm-fit-run-cache-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The §5.1 specimen, coarse, written out here (so that an edit of the shipped configs does
/// not move the golden key).
const CONFIG: &str = r#"
[specimen]
arm_thickness_mm = 12.7
width_mm = 25.4
length_mm = 305.0
load_line_mm = 10.0
crack_length_mm = 50.0

[adherend]
e = 70000.0
nu = 0.33

[cohesive]
tau_mpa = 11.6
k0_n_per_mm3 = 2940.0
g_ic_n_per_mm = 0.4663

[discretization]
adherend = [4.0, 2.0]
crack_path_dx = 2.0
cohesive = 0.5

[loading]
max_opening_mm = 2.0
steps = 60
"#;

/// [`CONFIG`] with its tables and keys in another order, comments and other number spellings.
const REORDERED: &str = r#"
# the same specimen
[loading]
steps = 60
max_opening_mm = 2.00

[discretization]
cohesive = 5e-1
crack_path_dx = 2.0
adherend = [4.0, 2.0]

[cohesive]
g_ic_n_per_mm = 0.4663
k0_n_per_mm3 = 2.94e3
tau_mpa = 11.6

[adherend]
nu = 0.33
e = 7.0e4

[specimen]
crack_length_mm = 50.0
load_line_mm = 10.0
length_mm = 305.0
width_mm = 25.4
arm_thickness_mm = 12.7
"#;

fn config() -> DcbConfig {
    toml::from_str(CONFIG).unwrap()
}

fn key(kind: &str, cfg: &DcbConfig, tau: f64, k0: f64) -> String {
    hex_digest(&run_key(
        "0.1.0",
        &canonical_model(kind, cfg),
        &ParamVector::tau_k0(tau, k0),
    ))
}

/// The key of a fixed input never changes (within one store format and numerics revision):
/// a new build, another process, another machine find the same entry. The SSPH key is its
/// numerics revision 2's (revision 1's was 90783bf5…); the beam model's, still at revision 1,
/// is the key written before revisions existed.
#[test]
fn the_key_of_a_fixed_input_is_golden() {
    assert_eq!(
        key("beam", &config(), 11.6, 2940.0),
        "eeb9263e7f67a7dfa08fb76c93a36f33a5ab1836c9c2f006ce511ac4262d3d1c",
        "the key of the same run changed: entries written before are lost (intended when STORE_FORMAT or the model's numerics revision is bumped)"
    );
    assert_eq!(
        key("ssph", &config(), 11.6, 2940.0),
        "17023b5659ff219b46f45019c016f317e8bb107514320ca3bbabd373037ca447",
        "the key of the same run changed: entries written before are lost (intended when STORE_FORMAT or the model's numerics revision is bumped)"
    );
}

/// Every leaf of the config (a number nudged, a flag flipped, an absent option given) moves
/// the key, as do the model kind, τ_cr, K₀ (by one ulp) and the crate version.
#[test]
fn every_input_of_a_curve_changes_the_key() {
    let cfg = config();
    let base = key("ssph", &cfg, 11.6, 2940.0);
    let value = serde_json::to_value(&cfg).unwrap();
    let mut paths = Vec::new();
    leaves(&value, &mut Vec::new(), &mut paths);
    let mut checked = 0;
    for path in &paths {
        for replacement in variants(pointer(&value, path)) {
            let mut v = value.clone();
            *pointer_mut(&mut v, path) = replacement.clone();
            let Ok(changed) = serde_json::from_value::<DcbConfig>(v) else {
                continue; // not a value of this field's type (e.g. a number for a table)
            };
            assert_ne!(
                key("ssph", &changed, 11.6, 2940.0),
                base,
                "{} = {replacement} leaves the key unchanged",
                path.join(".")
            );
            checked += 1;
        }
    }
    assert!(checked >= 25, "only {checked} fields checked");
    let ulp = |x: f64| f64::from_bits(x.to_bits() + 1);
    assert_ne!(key("beam", &cfg, 11.6, 2940.0), base);
    assert_ne!(key("ssph", &cfg, ulp(11.6), 2940.0), base);
    assert_ne!(key("ssph", &cfg, 11.6, ulp(2940.0)), base);
    let other = hex_digest(&run_key(
        "0.1.1",
        &canonical_model("ssph", &cfg),
        &ParamVector::tau_k0(11.6, 2940.0),
    ));
    assert_ne!(other, base);
}

/// What does not change a curve does not change the key: the layout and comments of the
/// TOML, defaults spelled out (the MLPG numerics, the mode II law equal to mode I), and how
/// the model is built (serial or parallel).
#[test]
fn nothing_else_changes_the_key() {
    let cfg = config();
    let base = key("ssph", &cfg, 11.6, 2940.0);
    let shuffled: DcbConfig = toml::from_str(REORDERED).unwrap();
    assert_eq!(key("ssph", &shuffled, 11.6, 2940.0), base);
    let mut spelled = cfg.clone();
    spelled.numerics = Some(Default::default());
    spelled.cohesive.tau_ii_mpa = Some(cfg.cohesive.tau_mpa);
    spelled.cohesive.k0_ii_n_per_mm3 = Some(cfg.cohesive.k0_n_per_mm3);
    spelled.cohesive.g_iic_n_per_mm = Some(cfg.cohesive.g_ic_n_per_mm);
    assert_eq!(key("ssph", &spelled, 11.6, 2940.0), base);
    let serial = ModeIForward::ssph(&cfg, czm_fit::par::Par::Seq).unwrap();
    let parallel = ModeIForward::ssph(&cfg, czm_fit::par::Par::default()).unwrap();
    assert_eq!(serial.canonical_identity(), parallel.canonical_identity());
    assert_eq!(serial.canonical_identity(), Some(&canonical_model("ssph", &cfg)[..]));
}

/// JSON pointer paths of every leaf (numbers, booleans, strings, nulls).
fn leaves(v: &serde_json::Value, at: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                at.push(k.clone());
                leaves(x, at, out);
                at.pop();
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(i.to_string());
                leaves(x, at, out);
                at.pop();
            }
        }
        _ => out.push(at.clone()),
    }
}

fn pointer<'a>(v: &'a serde_json::Value, path: &[String]) -> &'a serde_json::Value {
    v.pointer(&format!("/{}", path.join("/"))).unwrap()
}

fn pointer_mut<'a>(v: &'a mut serde_json::Value, path: &[String]) -> &'a mut serde_json::Value {
    v.pointer_mut(&format!("/{}", path.join("/"))).unwrap()
}

/// Other values of a leaf's type: a number nudged by 1 % (an integer by one), a flag
/// flipped, an absent option given as a number or a flag.
fn variants(v: &serde_json::Value) -> Vec<serde_json::Value> {
    use serde_json::json;
    match v {
        serde_json::Value::Number(n) if n.is_u64() => vec![json!(n.as_u64().unwrap() + 1)],
        serde_json::Value::Number(n) => {
            let x = n.as_f64().unwrap();
            vec![json!(if x == 0.0 { 0.01 } else { x * 1.01 })]
        }
        serde_json::Value::Bool(b) => vec![json!(!b)],
        serde_json::Value::Null => vec![json!(0.37), json!(true), json!("stress")],
        serde_json::Value::String(s) => vec![json!(if s == "strain" { "stress" } else { "strain" })],
        _ => Vec::new(),
    }
}

/// A beam model of the coarse config.
fn beam() -> ModeIForward {
    ModeIForward::beam(&config()).unwrap()
}

/// Curves compared bit for bit (NaN fields included: Debug prints every float exactly).
fn same(a: &czm_fit::solver::Curve, b: &czm_fit::solver::Curve) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

/// A second cache (another process) over the same folder answers from disk, bit for bit.
#[test]
fn a_second_cache_answers_from_disk_bit_for_bit() {
    let dir = scratch("roundtrip");
    let model = beam();
    let first = RunCache::with_store(Some(RunStore::open(&dir, 1 << 30).unwrap()));
    let computed = first.curve(&model, &ParamVector::tau_k0(11.6, 2940.0)).unwrap();
    assert_eq!((first.forward_runs(), first.disk_hits()), (1, 0));
    let second = RunCache::with_store(Some(RunStore::open(&dir, 1 << 30).unwrap()));
    let stored = second.curve(&model, &ParamVector::tau_k0(11.6, 2940.0)).unwrap();
    assert_eq!((second.forward_runs(), second.disk_hits()), (0, 1));
    assert!(same(&computed, &stored));
    let again = second.curve(&model, &ParamVector::tau_k0(11.6, 2940.0)).unwrap();
    assert_eq!((second.hits(), second.disk_hits()), (1, 1), "then from memory");
    assert!(same(&computed, &again));
    // another (τ_cr, K₀) is another entry
    second.curve(&model, &ParamVector::tau_k0(11.7, 2940.0)).unwrap();
    assert_eq!(second.forward_runs(), 1);
}

/// The one entry file of a store.
fn only_entry(dir: &Path) -> PathBuf {
    let mut files = Vec::new();
    for sub in std::fs::read_dir(dir.join(format!("v{STORE_FORMAT}")))
        .unwrap()
        .flatten()
    {
        if sub.path().is_dir() {
            files.extend(std::fs::read_dir(sub.path()).unwrap().flatten().map(|e| e.path()));
        }
    }
    assert_eq!(files.len(), 1, "{files:?}");
    files.pop().unwrap()
}

/// A truncated, a bit-flipped and an emptied entry are detected, removed and recomputed,
/// and the recomputed curve is stored sound again.
#[test]
fn corrupt_and_truncated_entries_are_recomputed() {
    let model = beam();
    for (name, damage) in [
        (
            "truncated",
            (|b: &mut Vec<u8>| b.truncate(b.len() / 2)) as fn(&mut Vec<u8>),
        ),
        ("flipped", |b: &mut Vec<u8>| {
            let i = b.len() / 3;
            b[i] ^= 1;
        }),
        ("empty", |b: &mut Vec<u8>| b.clear()),
    ] {
        let dir = scratch(name);
        let store = RunStore::open(&dir, 1 << 30).unwrap();
        let good = RunCache::with_store(Some(store.clone()))
            .curve(&model, &ParamVector::tau_k0(11.6, 2940.0))
            .unwrap();
        let entry = only_entry(&dir);
        let mut bytes = std::fs::read(&entry).unwrap();
        damage(&mut bytes);
        std::fs::write(&entry, &bytes).unwrap();
        let cache = RunCache::with_store(Some(store.clone()));
        let again = cache.curve(&model, &ParamVector::tau_k0(11.6, 2940.0)).unwrap();
        assert_eq!(
            (cache.forward_runs(), cache.disk_hits(), store.corrupt_entries()),
            (1, 0, 1),
            "{name}"
        );
        // recomputed: the same points (the run's timings differ)
        assert_eq!(format!("{:?}", good.points), format!("{:?}", again.points), "{name}");
        let third = RunCache::with_store(Some(store.clone()));
        third.curve(&model, &ParamVector::tau_k0(11.6, 2940.0)).unwrap();
        assert_eq!(third.disk_hits(), 1, "{name}: the recomputed entry is sound");
    }
}

/// Eight threads writing and reading one key at once: every read is no entry or the whole
/// curve, and the entry left is sound.
#[test]
fn concurrent_writers_of_one_key_leave_a_sound_entry() {
    let dir = scratch("threads");
    let store = RunStore::open(&dir, 1 << 30).unwrap();
    let model = beam();
    let curve = Arc::new(model.simulate(&ParamVector::tau_k0(11.6, 2940.0)).unwrap());
    let key = run_key(
        env!("CARGO_PKG_VERSION"),
        model.canonical_identity().unwrap(),
        &ParamVector::tau_k0(11.6, 2940.0),
    );
    std::thread::scope(|s| {
        for _ in 0..8 {
            s.spawn(|| {
                for _ in 0..40 {
                    store.put_key(&key, &curve).unwrap();
                    if let Some(c) = store.get_key(&key) {
                        assert!(same(&c, &curve));
                    }
                }
            });
        }
    });
    assert_eq!(store.corrupt_entries(), 0);
    assert!(same(&store.get_key(&key).unwrap(), &curve));
    only_entry(&dir); // no temporary file left
}

/// Four processes fitting the same record into one cache at once all succeed with the same
/// result and never meet a corrupt entry; a fifth answers everything from disk.
#[test]
fn concurrent_processes_share_one_cache() {
    let dir = scratch("processes");
    let cache = dir.join("cache");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fit = |k: usize| {
        Command::new(env!("CARGO_BIN_EXE_czm-fit"))
            .current_dir(repo)
            .args([
                "-q",
                "--model",
                "beam",
                "--n-points",
                "20",
                "--exp",
                "experiments/mode1.csv",
                "--config",
                "configs/campaign_a50_coarse.toml",
            ])
            .arg("--cache")
            .arg(&cache)
            .arg("--out")
            .arg(dir.join(format!("fit{k}")))
            .output()
            .unwrap()
    };
    let outputs: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4).map(|k| s.spawn(move || fit(k))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let refined = |k: usize| {
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(format!("fit{k}/fit.json"))).unwrap()).unwrap();
        (
            j["result"]["refined"].to_string(),
            j["result"]["cache_disk_hits"].as_u64().unwrap(),
            j["result"]["forward_runs"].as_u64().unwrap(),
        )
    };
    for (k, o) in outputs.iter().enumerate() {
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "fit {k}: {err}");
        assert!(!err.contains("corrupt"), "fit {k}: {err}");
        assert_eq!(refined(k).0, refined(0).0, "fit {k}");
    }
    let o = fit(4);
    assert!(o.status.success());
    let (result, disk_hits, runs) = refined(4);
    assert_eq!(result, refined(0).0);
    assert_eq!(runs, 0, "every run of the fifth fit is on disk");
    assert!(disk_hits > 20, "{disk_hits}");
}

/// Over its budget the store drops the least recently used entries (oldest modification
/// time: a hit renews it) down to 90 % of the budget.
#[test]
fn eviction_drops_the_least_recently_used_entries() {
    let dir = scratch("evict");
    let store = RunStore::open(&dir, 1 << 30).unwrap();
    let model = beam();
    let curve = model.simulate(&ParamVector::tau_k0(11.6, 2940.0)).unwrap();
    let keys: Vec<Vec<u8>> = (0..10).map(|k| format!("key {k}").into_bytes()).collect();
    let now = SystemTime::now();
    for (k, key) in keys.iter().enumerate() {
        store.put_key(key, &curve).unwrap();
        let age = Duration::from_secs(1000 - 10 * k as u64);
        let f = std::fs::File::options()
            .write(true)
            .open(store.entry_path(key))
            .unwrap();
        f.set_modified(now - age).unwrap();
    }
    // key 0 is the oldest write; a hit makes it the most recent
    assert!(store.get_key(&keys[0]).is_some());
    let size = std::fs::metadata(store.entry_path(&keys[0])).unwrap().len();
    let small = RunStore::open(&dir, 5 * size).unwrap(); // opening evicts
    let left: Vec<bool> = keys.iter().map(|k| small.entry_path(k).exists()).collect();
    assert_eq!(
        left,
        [true, false, false, false, false, false, false, true, true, true],
        "4 entries (≤ 90 % of 5) stay: the renewed key 0 and the 3 newest"
    );
}

/// A cache folder that cannot be created is refused before any run, naming the folder and
/// the way out; the command line writes nothing.
#[test]
fn an_unusable_cache_is_refused_before_any_run() {
    let dir = scratch("unusable");
    let file = dir.join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let bad = file.join("cache");
    let e = RunStore::open(&bad, 1 << 30).unwrap_err().to_string();
    assert!(
        e.contains("a-file/cache") && e.contains("--no-cache") && e.contains("CZM_FIT_CACHE"),
        "{e}"
    );
    let out = dir.join("fit");
    let o = Command::new(env!("CARGO_BIN_EXE_czm-fit"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["-q", "--model", "beam", "--exp", "experiments/mode1.csv", "--cache"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--no-cache"));
    assert!(!out.exists(), "nothing written");
}

/// A λ sweep rerun in a new process finds every forward run on disk: no run computed, the
/// same parameters bit for bit.
#[test]
fn a_rerun_sweep_computes_nothing() {
    let dir = scratch("sweep");
    let job = FitJob {
        n_points: 20,
        config: Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/campaign_a50_coarse.toml")),
        cache: RunStoreChoice::Disk {
            dir: dir.clone(),
            max_bytes: 1 << 30,
        },
        ..FitJob::new(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/mode1.csv"),
            ForwardKind::Beam,
        )
    };
    let first = sweep(&job, &[0.0, 0.5, 1.0], &Silent).unwrap();
    assert!(first.forward_runs > 20 && first.cache_disk_hits == 0);
    let second = sweep(&job, &[0.0, 0.5, 1.0], &Silent).unwrap();
    assert_eq!(second.forward_runs, 0);
    assert!(second.cache_disk_hits > 20, "{}", second.cache_disk_hits);
    for (a, b) in first.results.iter().zip(&second.results) {
        assert_eq!(format!("{:?}", a.refined), format!("{:?}", b.refined));
    }
}
