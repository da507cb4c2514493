//! The persistent run cache: forward runs on disk, content-addressed, shared by every process
//! (a λ sweep, a rerun, the tasks of a campaign) that uses the same directory.
//!
//! ```text
//! key bytes K = "czm-fit run" ‖ format ‖ crate version ‖ canonical(model kind, its numerics revision, config) ‖ bits(τ_cr) ‖ bits(K₀)
//! digest    D = SHA-256(K)                                  (FIPS 180-4; hex names the entry)
//! entry       = <dir>/v<STORE_FORMAT>/D[0..2]/D.run
//!             = MAGIC ‖ len(K) ‖ K ‖ len(P) ‖ P ‖ SHA-256(everything before)     P: the curve, bit exact
//! ```
//!
//! - **Canonical serialization** ([`canonical_bytes`]): the config as a JSON value, written
//!   with sorted object keys, numbers as their IEEE-754 bits (so no float formatting enters
//!   the key), absent optional fields (`null`) left out (a new optional field of a later
//!   config keeps the old keys), the MLPG defaults and the mode II law written out (absent =
//!   defaults: the same curve, the same key). Every other field of the config is keyed as
//!   written: a spelled-out default costs a miss, never a wrong hit.
//! - **Never trusted blindly.** A read checks the magic, the lengths, the checksum and that
//!   the stored K equals the requested one (a digest collision cannot return another run's
//!   curve); anything else is a corrupt entry: a warning, the entry removed, the run
//!   recomputed.
//! - **Concurrent writers.** An entry is written to a temporary name in its final folder and
//!   renamed over the final name (atomic on POSIX file systems, NFS included): a reader sees
//!   no entry or a complete one. No lock is held, not even across a write; two writers of one
//!   key write the same bytes, and the last rename wins.
//! - **Bounded size.** [`RunStore::evict`] (at open and every [`EVICT_EVERY`] writes of a
//!   process) removes the least recently used entries (by modification time; a hit touches
//!   its entry) until the store holds at most 90 % of its budget, and temporary files of
//!   killed writers older than an hour.
//! - Only successful runs are stored; a failed run is recomputed by the next process (its
//!   error, with the partial curve, stays in the memory cache of the process).
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, SystemTime};

use sha2::{Digest, Sha256};

use super::{ForwardModel, ParamVector};
use crate::error::InputError;
use crate::solver::{Curve, CurvePoint, CurveSensitivity, ProcessZone, RunStats};
use crate::specimen::DcbConfig;

/// Format of the key and of an entry; part of the key and of the folder name.
pub const STORE_FORMAT: u32 = 3;

/// First bytes of an entry.
const MAGIC: &[u8; 8] = b"CZMRUN01";

/// Writes of one process between two evictions.
pub const EVICT_EVERY: usize = 64;

/// Default budget of a store \[bytes\] (about 70 000 curves of 200 steps).
pub const DEFAULT_MAX_BYTES: u64 = 2 << 30;

/// Environment variable naming the cache directory (`--cache DIR` overrides it).
pub const CACHE_ENV: &str = "CZM_FIT_CACHE";

/// Where forward runs are cached.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum RunStoreChoice {
    /// In the process's memory only (`--no-cache`; the library's default).
    #[default]
    Memory,
    /// In memory and in the persistent store at `dir`, at most `max_bytes` on disk.
    Disk {
        /// The store's root folder.
        dir: PathBuf,
        /// Budget \[bytes\].
        max_bytes: u64,
    },
}

impl RunStoreChoice {
    /// The command line's choice: memory only with `no_cache`, else `dir`, else `$CZM_FIT_CACHE`,
    /// else [`default_dir`]; memory only when no directory can be named (no `HOME`).
    pub fn from_cli(dir: Option<PathBuf>, no_cache: bool, max_bytes: u64) -> Self {
        if no_cache {
            return Self::Memory;
        }
        match dir.or_else(default_dir) {
            Some(dir) => Self::Disk { dir, max_bytes },
            None => Self::Memory,
        }
    }

    /// The store of this choice, opened (None for memory only).
    ///
    /// # Errors
    /// As [`RunStore::open`].
    pub fn open(&self) -> Result<Option<RunStore>, InputError> {
        match self {
            Self::Memory => Ok(None),
            Self::Disk { dir, max_bytes } => RunStore::open(dir, *max_bytes).map(Some),
        }
    }
}

/// `$CZM_FIT_CACHE`, else `$XDG_CACHE_HOME/czm-fit/runs`, else `$HOME/.cache/czm-fit/runs`.
pub fn default_dir() -> Option<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    var(CACHE_ENV)
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("czm-fit/runs")))
        .or_else(|| var("HOME").map(|d| d.join(".cache/czm-fit/runs")))
}

/// The canonical bytes of a JSON value (see the module doc): sorted keys, numbers by their
/// bits, `null` members left out.
pub fn canonical_bytes(v: &serde_json::Value, out: &mut Vec<u8>) {
    use serde_json::Value;
    let len = |out: &mut Vec<u8>, n: usize| out.extend_from_slice(&(n as u64).to_le_bytes());
    match v {
        Value::Null => out.push(b'n'),
        Value::Bool(b) => out.push(if *b { b't' } else { b'f' }),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                out.push(b'u');
                out.extend_from_slice(&u.to_le_bytes());
            } else if let Some(i) = n.as_i64() {
                out.push(b'i');
                out.extend_from_slice(&i.to_le_bytes());
            } else {
                out.push(b'd');
                out.extend_from_slice(&n.as_f64().unwrap_or(f64::NAN).to_bits().to_le_bytes());
            }
        }
        Value::String(s) => {
            out.push(b's');
            len(out, s.len());
            out.extend_from_slice(s.as_bytes());
        }
        Value::Array(a) => {
            out.push(b'a');
            len(out, a.len());
            a.iter().for_each(|x| canonical_bytes(x, out));
        }
        Value::Object(m) => {
            let mut members: Vec<(&String, &Value)> = m.iter().filter(|(_, x)| !x.is_null()).collect();
            members.sort_by(|a, b| a.0.cmp(b.0));
            out.push(b'o');
            len(out, members.len());
            for (k, x) in members {
                canonical_bytes(&Value::String(k.clone()), out);
                canonical_bytes(x, out);
            }
        }
    }
}

/// Revision of the numerics of the forward model `kind` within one crate version: part of
/// its canonical description, so that a change of the code that changes the curves of one
/// model (a step rule, the choice of the controlled separation) is never answered with a
/// curve the code before it computed, while the other model's entries stay valid. Bump it
/// with every such change. Revision 1 writes nothing: the keys written before revisions
/// existed are revision 1's.
/// - ssph 2: a separation step whose Newton fails is retried controlling a point ahead of
///   the crack tip (a bridging law's tip part not failed) before the step is cut.
fn numerics_revision(kind: &str) -> u64 {
    match kind {
        "ssph" => 2,
        _ => 1,
    }
}

/// The canonical description of a mode I forward model: `kind` (`ssph`, `beam`), its
/// [`numerics_revision`], and every field of `cfg`, the MLPG defaults and the mode II law
/// written out.
pub fn canonical_model(kind: &str, cfg: &DcbConfig) -> Vec<u8> {
    let mut cfg = cfg.clone();
    cfg.numerics = Some(cfg.numerics.unwrap_or_default());
    let law = cfg.cohesive_params();
    cfg.cohesive.tau_ii_mpa = Some(law.tau_ii);
    cfg.cohesive.k0_ii_n_per_mm3 = Some(law.k0_ii);
    cfg.cohesive.g_iic_n_per_mm = Some(law.g_iic);
    let value = serde_json::to_value(&cfg).unwrap_or(serde_json::Value::Null);
    let mut out = Vec::new();
    canonical_bytes(&serde_json::Value::String(kind.to_string()), &mut out);
    let revision = numerics_revision(kind);
    if revision > 1 {
        canonical_bytes(&serde_json::Value::from(revision), &mut out);
    }
    canonical_bytes(&value, &mut out);
    out
}

/// The key bytes K of the run of a model with canonical description `model` at the fitted
/// parameters `p` (each name with the exact bits of its value, in order), for crate version
/// `version`.
pub fn run_key(version: &str, model: &[u8], p: &ParamVector) -> Vec<u8> {
    let mut k = b"czm-fit run\0".to_vec();
    k.extend_from_slice(&STORE_FORMAT.to_le_bytes());
    k.extend_from_slice(&(version.len() as u64).to_le_bytes());
    k.extend_from_slice(version.as_bytes());
    k.extend_from_slice(&(model.len() as u64).to_le_bytes());
    k.extend_from_slice(model);
    k.extend_from_slice(&(p.names.len() as u64).to_le_bytes());
    for (name, value) in p.pairs() {
        k.extend_from_slice(&(name.len() as u64).to_le_bytes());
        k.extend_from_slice(name.as_bytes());
        k.extend_from_slice(&value.to_bits().to_le_bytes());
    }
    k
}

/// Lower-case hex of SHA-256 of `bytes`.
pub fn hex_digest(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The persistent store of forward runs (see the module doc). Cheap to clone: clones share
/// the folder and the counters.
#[derive(Clone, Debug)]
pub struct RunStore {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    /// `<root>/v<STORE_FORMAT>`.
    dir: PathBuf,
    max_bytes: u64,
    writes: AtomicUsize,
    corrupt: AtomicUsize,
    temp_counter: AtomicUsize,
}

/// The error of a cache folder that cannot be used, naming it and the way out.
fn unwritable(dir: &Path, e: &io::Error) -> InputError {
    InputError::Requirement {
        field: "cache",
        requirement: "a writable directory (choose one with --cache DIR or CZM_FIT_CACHE, or run with --no-cache)",
        value: format!("{}: {e}", dir.display()),
    }
}

impl RunStore {
    /// Opens (creates) the store under `root`, checks that it is writable by writing and
    /// removing a probe file, and evicts down to `max_bytes`: all before any run starts.
    ///
    /// # Errors
    /// [`InputError::Requirement`] (`cache`) naming the folder and the system's reason when
    /// it cannot be created or written, or when `max_bytes` is 0.
    pub fn open(root: &Path, max_bytes: u64) -> Result<Self, InputError> {
        InputError::require(max_bytes > 0, "cache size", "> 0 bytes", max_bytes)?;
        let dir = root.join(format!("v{STORE_FORMAT}"));
        fs::create_dir_all(&dir).map_err(|e| unwritable(root, &e))?;
        // one probe per open: the tasks of a local campaign open stores concurrently in one
        // process, and a probe named by the process id alone was removed under another open
        static PROBES: AtomicUsize = AtomicUsize::new(0);
        let probe = dir.join(format!(
            ".probe.{}.{}",
            std::process::id(),
            PROBES.fetch_add(1, Ordering::Relaxed)
        ));
        fs::write(&probe, b"probe")
            .and_then(|()| fs::remove_file(&probe))
            .map_err(|e| unwritable(root, &e))?;
        let store = Self {
            inner: Arc::new(Inner {
                dir,
                max_bytes,
                writes: AtomicUsize::new(0),
                corrupt: AtomicUsize::new(0),
                temp_counter: AtomicUsize::new(0),
            }),
        };
        store.evict();
        Ok(store)
    }

    /// The folder of the entries (`<root>/v<STORE_FORMAT>`).
    pub fn dir(&self) -> &Path {
        &self.inner.dir
    }

    /// Corrupt entries met (and removed) by this store's clones.
    pub fn corrupt_entries(&self) -> usize {
        self.inner.corrupt.load(Ordering::Relaxed)
    }

    /// The entry file of key bytes `key`.
    pub fn entry_path(&self, key: &[u8]) -> PathBuf {
        let d = hex_digest(key);
        self.inner.dir.join(&d[..2]).join(format!("{d}.run"))
    }

    /// The key bytes of `model`'s run at `p`, if the model has a canonical description.
    fn key_of(model: &dyn ForwardModel, p: &ParamVector) -> Option<Vec<u8>> {
        let m = model.canonical_identity()?;
        Some(run_key(env!("CARGO_PKG_VERSION"), m, p))
    }

    /// The stored curve of `model` at `p`, if there is a sound entry; a corrupt one is
    /// reported on stderr, removed, and answered as a miss.
    pub fn get(&self, model: &dyn ForwardModel, p: &ParamVector) -> Option<Curve> {
        self.get_key(&Self::key_of(model, p)?)
    }

    /// [`Self::get`] by key bytes.
    pub fn get_key(&self, key: &[u8]) -> Option<Curve> {
        let path = self.entry_path(key);
        let bytes = fs::read(&path).ok()?;
        match decode_entry(&bytes, key) {
            Ok(curve) => {
                // least recently used = oldest modification time: a hit renews it
                let _ = fs::File::options()
                    .write(true)
                    .open(&path)
                    .and_then(|f| f.set_modified(SystemTime::now()));
                Some(curve)
            }
            Err(why) => {
                self.inner.corrupt.fetch_add(1, Ordering::Relaxed);
                eprintln!(
                    "warning: run cache: {} is corrupt ({why}); removed, the run is recomputed",
                    path.display()
                );
                let _ = fs::remove_file(&path);
                None
            }
        }
    }

    /// Stores `curve` as the run of `model` at `p` (nothing for a model without a canonical
    /// description). A failed write is reported on stderr and otherwise ignored: the cache
    /// is an optimization.
    pub fn put(&self, model: &dyn ForwardModel, p: &ParamVector, curve: &Curve) {
        if let Some(key) = Self::key_of(model, p) {
            if let Err(e) = self.put_key(&key, curve) {
                eprintln!("warning: run cache: could not write to {}: {e}", self.dir().display());
            }
        }
    }

    /// [`Self::put`] by key bytes.
    ///
    /// # Errors
    /// The file system's.
    pub fn put_key(&self, key: &[u8], curve: &Curve) -> io::Result<()> {
        let path = self.entry_path(key);
        let folder = path.parent().unwrap_or(&self.inner.dir);
        fs::create_dir_all(folder)?;
        let n = self.inner.temp_counter.fetch_add(1, Ordering::Relaxed);
        let temp = folder.join(format!(
            ".tmp.{}.{n}.{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let write = || -> io::Result<()> {
            let mut f = fs::File::create(&temp)?;
            f.write_all(&encode_entry(key, curve))?;
            fs::rename(&temp, &path)
        };
        let r = write();
        if r.is_err() {
            let _ = fs::remove_file(&temp);
        }
        if self.inner.writes.fetch_add(1, Ordering::Relaxed) % EVICT_EVERY == EVICT_EVERY - 1 {
            self.evict();
        }
        r
    }

    /// Removes the least recently used entries until the store holds at most 90 % of its
    /// budget, and temporary files older than an hour; returns (entries, bytes) removed.
    /// Entries that vanish meanwhile (another process evicting) are skipped.
    pub fn evict(&self) -> (usize, u64) {
        let mut entries: Vec<(SystemTime, u64, PathBuf)> = Vec::new();
        let now = SystemTime::now();
        for sub in fs::read_dir(&self.inner.dir).into_iter().flatten().flatten() {
            for e in fs::read_dir(sub.path()).into_iter().flatten().flatten() {
                let Ok(meta) = e.metadata() else { continue };
                let modified = meta.modified().unwrap_or(now);
                let name = e.file_name();
                if name.to_string_lossy().starts_with(".tmp.") {
                    if now.duration_since(modified).unwrap_or_default() > Duration::from_secs(3600) {
                        let _ = fs::remove_file(e.path());
                    }
                    continue;
                }
                entries.push((modified, meta.len(), e.path()));
            }
        }
        let mut total: u64 = entries.iter().map(|e| e.1).sum();
        if total <= self.inner.max_bytes {
            return (0, 0);
        }
        entries.sort();
        let target = self.inner.max_bytes / 10 * 9;
        let (mut n, mut freed) = (0, 0);
        for (_, len, path) in entries {
            if total <= target {
                break;
            }
            if fs::remove_file(&path).is_ok() {
                total -= len;
                freed += len;
                n += 1;
            }
        }
        (n, freed)
    }
}

/// An entry's bytes (see the module doc).
fn encode_entry(key: &[u8], curve: &Curve) -> Vec<u8> {
    let payload = encode_curve(curve);
    let mut b = Vec::with_capacity(64 + key.len() + payload.len());
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(key.len() as u64).to_le_bytes());
    b.extend_from_slice(key);
    b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    b.extend_from_slice(&payload);
    let sum = Sha256::digest(&b);
    b.extend_from_slice(&sum);
    b
}

/// The curve of an entry for `key`, or why the entry is not sound.
fn decode_entry(b: &[u8], key: &[u8]) -> Result<Curve, &'static str> {
    if b.len() < MAGIC.len() + 16 + 32 {
        return Err("truncated");
    }
    let (body, sum) = b.split_at(b.len() - 32);
    if Sha256::digest(body).as_slice() != sum {
        return Err("checksum mismatch");
    }
    let mut r = Reader { b: body, at: 0 };
    if r.take(MAGIC.len()) != Some(&MAGIC[..]) {
        return Err("not an entry of this format");
    }
    let key_len = r.u64().ok_or("truncated")? as usize;
    if r.take(key_len) != Some(key) {
        return Err("key mismatch");
    }
    let len = r.u64().ok_or("truncated")? as usize;
    let payload = r.take(len).ok_or("truncated")?;
    if r.at != body.len() {
        return Err("trailing bytes");
    }
    decode_curve(payload).ok_or("malformed curve")
}

/// A curve, every number by its bits (a stored curve equals the computed one bit for bit).
fn encode_curve(c: &Curve) -> Vec<u8> {
    let mut b = Vec::with_capacity(16 + c.points.len() * 20 * 8);
    let mut f = |v: f64| b.extend_from_slice(&v.to_bits().to_le_bytes());
    // destructured without `..`: a new field of the curve is a compile error here
    let RunStats {
        steps,
        newton_iterations,
        cutbacks,
        max_active,
        failed_points,
        process_zone: ProcessZone { length_mm, nodes },
        seconds_parameter_setup,
        seconds_stepping,
    } = c.stats;
    for u in [steps, newton_iterations, cutbacks, max_active, failed_points, nodes] {
        f(f64::from_bits(u as u64));
    }
    for v in [length_mm, seconds_parameter_setup, seconds_stepping] {
        f(v);
    }
    f(f64::from_bits(c.points.len() as u64));
    for p in &c.points {
        let CurvePoint {
            opening_mm,
            load_n,
            delta1_mm,
            delta2_mm,
            load2_n,
            crack_length_mm,
            process_zone_mm,
            t_stress_mpa,
            dissipated_nmm,
            dissipated_by_mode_nmm,
            tip_dissipated_n_per_mm,
            external_work_nmm,
            mean_separation_mm,
            newton_iterations,
            path_controlled,
        } = *p;
        for v in [
            opening_mm,
            load_n,
            delta1_mm,
            delta2_mm,
            load2_n,
            crack_length_mm,
            process_zone_mm,
            t_stress_mpa,
            dissipated_nmm,
            dissipated_by_mode_nmm[0],
            dissipated_by_mode_nmm[1],
            tip_dissipated_n_per_mm[0],
            tip_dissipated_n_per_mm[1],
            external_work_nmm,
            mean_separation_mm[0],
            mean_separation_mm[1],
        ] {
            f(v);
        }
        f(f64::from_bits(newton_iterations as u64));
        f(f64::from_bits(u64::from(path_controlled)));
    }
    // the direct sensitivities: their parameters (none: 0), then the rates per point
    let CurveSensitivity {
        parameters,
        opening,
        load,
    } = c.sensitivity.clone().unwrap_or_default();
    f(f64::from_bits(parameters.len() as u64));
    for j in parameters {
        f(f64::from_bits(j as u64));
    }
    for v in opening.into_iter().chain(load) {
        f(v);
    }
    b
}

/// The inverse of [`encode_curve`].
fn decode_curve(b: &[u8]) -> Option<Curve> {
    let mut r = Reader { b, at: 0 };
    let mut u = || r.u64().map(|v| v as usize);
    let (steps, newton_iterations, cutbacks, max_active, failed_points, nodes) = (u()?, u()?, u()?, u()?, u()?, u()?);
    let stats = RunStats {
        steps,
        newton_iterations,
        cutbacks,
        max_active,
        failed_points,
        process_zone: ProcessZone {
            length_mm: r.f64()?,
            nodes,
        },
        seconds_parameter_setup: r.f64()?,
        seconds_stepping: r.f64()?,
    };
    let n = r.u64()? as usize;
    // each point takes 18 words: refuse a count the bytes cannot hold before allocating
    if n.checked_mul(18 * 8)? > b.len() - r.at {
        return None;
    }
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        let mut v = [0.0; 16];
        for x in &mut v {
            *x = r.f64()?;
        }
        points.push(CurvePoint {
            opening_mm: v[0],
            load_n: v[1],
            delta1_mm: v[2],
            delta2_mm: v[3],
            load2_n: v[4],
            crack_length_mm: v[5],
            process_zone_mm: v[6],
            t_stress_mpa: v[7],
            dissipated_nmm: v[8],
            dissipated_by_mode_nmm: [v[9], v[10]],
            tip_dissipated_n_per_mm: [v[11], v[12]],
            external_work_nmm: v[13],
            mean_separation_mm: [v[14], v[15]],
            newton_iterations: r.u64()? as usize,
            path_controlled: match r.u64()? {
                0 => false,
                1 => true,
                _ => return None,
            },
        });
    }
    let k = r.u64()? as usize;
    // k indices and 2 n k rates remain
    if k.checked_mul(2 * n + 1)?.checked_mul(8)? != b.len() - r.at {
        return None;
    }
    let sensitivity = if k == 0 {
        None
    } else {
        let parameters = (0..k)
            .map(|_| r.u64().map(|j| j as usize))
            .collect::<Option<Vec<_>>>()?;
        let mut rates = || (0..n * k).map(|_| r.f64()).collect::<Option<Vec<_>>>();
        let opening = rates()?;
        let load = rates()?;
        Some(CurveSensitivity {
            parameters,
            opening,
            load,
        })
    };
    Some(Curve {
        points,
        stats,
        sensitivity,
    })
}

/// A cursor over little-endian words.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8).map(|s| u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
    }
    fn f64(&mut self) -> Option<f64> {
        self.u64().map(f64::from_bits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> Curve {
        let mut p = CurvePoint::unloaded(50.0);
        let mut points = vec![p];
        p.opening_mm = 0.1;
        p.load_n = 123.456;
        p.newton_iterations = 3;
        p.path_controlled = true;
        p.tip_dissipated_n_per_mm = [0.4, f64::NAN];
        points.push(p);
        Curve {
            points,
            stats: RunStats {
                steps: 2,
                newton_iterations: 3,
                process_zone: ProcessZone {
                    length_mm: 1.5,
                    nodes: 4,
                },
                seconds_stepping: 0.25,
                ..RunStats::default()
            },
            // two points, two parameters (the second listed first)
            sensitivity: Some(CurveSensitivity {
                parameters: vec![1, 0],
                opening: vec![0.0, 0.0, 1e-3, -2e-4],
                load: vec![0.0, 0.0, 12.5, f64::MIN_POSITIVE],
            }),
        }
    }

    /// Bitwise equality (NaN fields included).
    fn same(a: &Curve, b: &Curve) -> bool {
        encode_curve(a) == encode_curve(b) && a.points.len() == b.points.len()
    }

    #[test]
    fn a_curve_comes_back_bit_for_bit() {
        let c = curve();
        let key = b"k".to_vec();
        let back = decode_entry(&encode_entry(&key, &c), &key).unwrap();
        assert!(same(&c, &back));
        assert!(back.points[1].tip_dissipated_n_per_mm[1].is_nan());
        assert_eq!(back.points[1].load_n.to_bits(), 123.456f64.to_bits());
        assert!(back.points[1].path_controlled);
    }

    #[test]
    fn every_damaged_entry_is_refused() {
        let (c, key) = (curve(), b"key".to_vec());
        let good = encode_entry(&key, &c);
        assert_eq!(decode_entry(&good, b"other").unwrap_err(), "key mismatch");
        for cut in [0, 10, good.len() / 2, good.len() - 1] {
            assert!(decode_entry(&good[..cut], &key).is_err(), "truncated at {cut}");
        }
        for at in [0, 9, good.len() / 2, good.len() - 1] {
            let mut bad = good.clone();
            bad[at] ^= 0x40;
            assert!(decode_entry(&bad, &key).is_err(), "flipped byte {at}");
        }
    }

    #[test]
    fn canonical_bytes_sort_keys_and_drop_nulls() {
        let a = serde_json::json!({"b": 1.5, "a": [1, -2, true], "c": null});
        let b = serde_json::json!({"a": [1, -2, true], "b": 1.5});
        let (mut x, mut y) = (Vec::new(), Vec::new());
        canonical_bytes(&a, &mut x);
        canonical_bytes(&b, &mut y);
        assert_eq!(x, y);
        let mut z = Vec::new();
        canonical_bytes(
            &serde_json::json!({"a": [1, -2, true], "b": 1.5000000000000002}),
            &mut z,
        );
        assert_ne!(x, z, "one ulp changes the bytes");
    }

    #[test]
    fn sha256_is_the_standard_one() {
        // FIPS 180-4 test vector "abc"
        assert_eq!(
            hex_digest(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
