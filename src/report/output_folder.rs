//! Output folders that never lose data (docs/outputs.md, "How results are written").
//!
//! A command opens its `--out` folder with [`OutputFolder::begin`] before its work starts,
//! writes every file into [`OutputFolder::path`] (a hidden staging folder beside `out`) and
//! puts the result in place with [`OutputFolder::commit`]:
//!
//! - `out` may not be an existing file, nor hold one of the command's input files (the record,
//!   the config, a `--gic-from` summary …): a run would otherwise replace what it reads;
//! - `<out>.lock` beside `out` names the run that writes it (pid, host, command line, start).
//!   It is held with `flock`, which the system releases when the process ends however it
//!   ends, so a lock left by a killed run is recognized as stale and taken over, while a
//!   second run into a folder that is being written refuses, naming the holder;
//! - the new folder is the staging folder, complete, plus the entries of the old folder that
//!   are not outputs of the same command (a `stdout.txt`, another bench's table, a nested
//!   results folder: hard links, so nothing is copied), and it replaces the old folder in one
//!   `renameat2(RENAME_EXCHANGE)`. Which entries a command wrote is kept in
//!   `.czm-fit-outputs.json` inside the folder, so that a later run of the same command drops
//!   the files it no longer writes (a mode I `reduce` after a mixed one: no stale `locus.png`).
//!
//! An interrupted or failed run therefore leaves `out` as the old complete folder or the new
//! complete one. Dropping an [`OutputFolder`] without committing removes the staging folder
//! and the lock; after a kill (SIGKILL, power loss) the next run into the same `out` removes
//! what was left. [`clean_up_on_interrupt`] makes SIGINT and SIGTERM do that cleanup at once.
use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::os::unix::fs::MetadataExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{SystemTime, UNIX_EPOCH};

/// The first line of every lock file.
const LOCK_MARK: &str = "czm-fit output lock";

/// The record, inside a result folder, of which entries each command wrote.
pub const MANIFEST: &str = ".czm-fit-outputs.json";

/// Why an output folder cannot be opened or put in place.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// `out` is an existing file.
    #[error("--out {out} is an existing file: choose a folder")]
    NotAFolder {
        /// The folder as given.
        out: PathBuf,
    },
    /// An ancestor of `out` is an existing file.
    #[error("--out {out} lies inside {file}, which is a file: choose a folder")]
    InsideAFile {
        /// The folder as given.
        out: PathBuf,
        /// Its ancestor that is a file.
        file: PathBuf,
    },
    /// `out` is, or holds, an input of the command.
    #[error("--out {out} holds the input {input}: the run would replace what it reads; choose another output folder")]
    HoldsInput {
        /// The folder as given.
        out: PathBuf,
        /// The input file as given.
        input: PathBuf,
    },
    /// `out` names no folder that can be created (`/`, `..`).
    #[error("--out {out} does not name a folder that can be written: {why}")]
    Unusable {
        /// The folder as given.
        out: PathBuf,
        /// Why.
        why: String,
    },
    /// Another run is writing `out`.
    #[error("--out {out} is being written by another run ({holder}; lock {lock}): wait for it to end or choose another folder")]
    Locked {
        /// The folder as given.
        out: PathBuf,
        /// The holder: pid, host, command line, since when.
        holder: String,
        /// The lock file.
        lock: PathBuf,
    },
    /// A file system operation failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
}

/// `io::Result` → [`OutputError::Io`] naming `path`.
fn at<T>(path: &Path, r: io::Result<T>) -> Result<T, OutputError> {
    r.map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The folder of one run: the lock is held and the staging folder exists from
/// [`OutputFolder::begin`] until [`OutputFolder::commit`] or the drop.
#[derive(Debug)]
pub struct OutputFolder {
    /// `out` as the user gave it (what is printed).
    shown: PathBuf,
    /// `out` with its parent canonicalized: where the result goes.
    target: PathBuf,
    /// The hidden staging folder beside `target`.
    staging: PathBuf,
    /// The command, naming its entries in the manifest.
    command: String,
    /// Folders that `begin` created to hold `out` (outermost first), removed again when
    /// nothing is committed and they are empty.
    created: Vec<PathBuf>,
    /// What `begin` found and cleaned (a stale lock, an interrupted run's staging folder).
    notes: Vec<String>,
    lock: Option<Lock>,
}

impl OutputFolder {
    /// Checks `out` against the command's `inputs`, takes the lock and creates the staging
    /// folder, before any work. `command` names the command's outputs in the manifest
    /// ("fit", "bench forward" …): the entries of the old folder that the same command wrote
    /// are replaced, all others are kept.
    ///
    /// # Errors
    /// [`OutputError`]: `out` is a file, holds an input, cannot be created, or is locked.
    pub fn begin(out: &Path, command: &str, inputs: &[&Path]) -> Result<Self, OutputError> {
        let unusable = |why: &str| OutputError::Unusable {
            out: out.to_path_buf(),
            why: why.into(),
        };
        refuse_unsafe_out(out, inputs)?;
        let mut created = Vec::new();
        let absolute = if out.exists() {
            at(out, out.canonicalize())?
        } else {
            let name = out.file_name().ok_or_else(|| unusable("it ends in `..`"))?;
            let parent = match out.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            created = create_ancestors(parent)?;
            at(parent, parent.canonicalize())?.join(name)
        };
        let (Some(parent), Some(name)) = (absolute.parent(), absolute.file_name()) else {
            return Err(unusable("it is the root of the file system"));
        };
        let name = name.to_string_lossy().into_owned();
        let mut folder = OutputFolder {
            shown: out.to_path_buf(),
            staging: parent.join(format!(".{name}.partial-{}", std::process::id())),
            target: absolute.clone(),
            command: command.to_string(),
            created,
            notes: Vec::new(),
            lock: None,
        };
        let lock = Lock::take(&parent.join(format!("{name}.lock")), out)?;
        if let Some(stale) = &lock.stale {
            folder
                .notes
                .push(format!("took over the lock of an ended run ({stale})"));
        }
        folder.lock = Some(lock);
        folder.clean_leftovers(parent, &name)?;
        at(&folder.staging, fs::create_dir(&folder.staging))?;
        active().push(folder.staging.clone(), folder.lock_path());
        Ok(folder)
    }

    /// Where the writers write: the staging folder.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Where `written` (a path inside [`OutputFolder::path`]) is after the commit, as the
    /// user named the folder.
    pub fn shown(&self, written: &Path) -> PathBuf {
        written
            .strip_prefix(&self.staging)
            .map_or_else(|_| written.to_path_buf(), |rel| self.shown.join(rel))
    }

    /// The folder as the user named it.
    pub fn out(&self) -> &Path {
        &self.shown
    }

    /// What opening the folder found and cleaned up (a stale lock, an interrupted run).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The lock file (while held).
    fn lock_path(&self) -> PathBuf {
        self.lock.as_ref().map(|l| l.path.clone()).unwrap_or_default()
    }

    /// Removes what interrupted runs into the same folder left beside it (the lock is held,
    /// so every other staging folder is stale); a folder set aside by the fallback of
    /// [`put_in_place`] while `out` is missing is put back first.
    fn clean_leftovers(&mut self, parent: &Path, name: &str) -> Result<(), OutputError> {
        let (partial, aside) = (format!(".{name}.partial-"), format!(".{name}.old-"));
        for entry in at(parent, fs::read_dir(parent))?.flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            let path = entry.path();
            if file.starts_with(&aside) && !self.target.exists() {
                at(&self.target, fs::rename(&path, &self.target))?;
                self.notes.push(format!(
                    "restored {} from {file}, set aside by an interrupted run",
                    self.shown.display()
                ));
            } else if file.starts_with(&partial) || file.starts_with(&aside) {
                at(&path, fs::remove_dir_all(&path))?;
                self.notes.push(format!("removed {file}, left by an interrupted run"));
            }
        }
        Ok(())
    }

    /// Puts the staging folder in place as `out`, with the old folder's entries that are not
    /// this command's outputs (nor the report of its last failure, [`Self::commit_failure`]),
    /// then removes the old folder and the lock.
    ///
    /// # Errors
    /// [`OutputError::Io`]; `out` is then the old folder, untouched.
    pub fn commit(self) -> Result<(), OutputError> {
        self.commit_as(false)
    }

    /// Puts the report of a failed run in place: as [`Self::commit`], but the command's
    /// outputs of its last successful run stay, and only the report of its last failure is
    /// replaced; the report's entries are named in the manifest as the command's failure
    /// (`"<command> failed"`), which the next successful run removes.
    ///
    /// # Errors
    /// As [`Self::commit`].
    pub fn commit_failure(self) -> Result<(), OutputError> {
        self.commit_as(true)
    }

    fn commit_as(mut self, failure: bool) -> Result<(), OutputError> {
        let mut guard = active();
        let fresh = entry_names(&self.staging)?;
        let failure_key = format!("{} failed", self.command);
        let key = if failure {
            failure_key.clone()
        } else {
            self.command.clone()
        };
        let mut manifest = Manifest::default();
        if self.target.is_dir() {
            manifest = Manifest::read(&self.target.join(MANIFEST));
            let mut stale = manifest.outputs.remove(&failure_key).unwrap_or_default();
            if !failure {
                stale.extend(manifest.outputs.remove(&self.command).unwrap_or_default());
            }
            for name in entry_names(&self.target)? {
                if name != MANIFEST && !fresh.contains(&name) && !stale.contains(&name) {
                    let (from, to) = (self.target.join(&name), self.staging.join(&name));
                    at(&from, link_tree(&from, &to))?;
                }
            }
        } else if self.target.exists() {
            return Err(OutputError::NotAFolder {
                out: self.shown.clone(),
            });
        }
        for names in manifest.outputs.values_mut() {
            names.retain(|n| !fresh.contains(n));
        }
        manifest.outputs.insert(key, fresh);
        manifest.write(&self.staging.join(MANIFEST))?;
        at(&self.staging, sync_tree(&self.staging))?;
        put_in_place(&self.staging, &self.target)?;
        // The staging path now holds the old folder (or nothing).
        if self.staging.exists() {
            at(&self.staging, fs::remove_dir_all(&self.staging))?;
        }
        if let Some(parent) = self.target.parent() {
            let _ = File::open(parent).and_then(|d| d.sync_all());
        }
        self.created.clear();
        self.lock = None;
        guard.remove(&self.staging);
        Ok(())
    }
}

/// Refuses an output folder `out` that is an existing file or is, or holds, one of `inputs`
/// (a run would replace what it reads); a folder that does not exist yet holds nothing.
///
/// # Errors
/// [`OutputError::NotAFolder`], [`OutputError::InsideAFile`] or [`OutputError::HoldsInput`].
pub fn refuse_unsafe_out(out: &Path, inputs: &[&Path]) -> Result<(), OutputError> {
    if out.is_file() {
        return Err(OutputError::NotAFolder { out: out.to_path_buf() });
    }
    if let Some(file) = out.ancestors().skip(1).find(|a| a.is_file()) {
        return Err(OutputError::InsideAFile {
            out: out.to_path_buf(),
            file: file.to_path_buf(),
        });
    }
    let Ok(absolute) = out.canonicalize() else {
        return Ok(());
    };
    match inputs
        .iter()
        .find(|i| i.canonicalize().is_ok_and(|i| i.starts_with(&absolute)))
    {
        Some(input) => Err(OutputError::HoldsInput {
            out: out.to_path_buf(),
            input: input.to_path_buf(),
        }),
        None => Ok(()),
    }
}

impl Drop for OutputFolder {
    /// Without a commit: the staging folder, the lock and the folders `begin` created go;
    /// `out` is untouched.
    fn drop(&mut self) {
        let mut guard = active();
        if self.lock.is_some() {
            let _ = fs::remove_dir_all(&self.staging);
        }
        self.lock = None;
        guard.remove(&self.staging);
        drop(guard);
        for dir in self.created.iter().rev() {
            let _ = fs::remove_dir(dir);
        }
    }
}

/// Creates the missing ancestors of `dir`; returns those created, outermost first.
fn create_ancestors(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && !a.exists())
        .map(Path::to_path_buf)
        .collect();
    at(dir, fs::create_dir_all(dir))?;
    Ok(missing.into_iter().rev().collect())
}

/// The names of the entries of `dir`, sorted.
fn entry_names(dir: &Path) -> Result<Vec<String>, OutputError> {
    let mut names: Vec<String> = at(dir, fs::read_dir(dir))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    Ok(names)
}

/// Rebuilds `from` at `to` with hard links to its files (a copy where a link is refused),
/// so that an entry the new folder keeps costs no copy and a file still being appended to
/// (a redirected `stdout.txt`) stays one file.
fn link_tree(from: &Path, to: &Path) -> io::Result<()> {
    let meta = fs::symlink_metadata(from)?;
    if meta.is_dir() {
        fs::create_dir(to)?;
        for entry in fs::read_dir(from)? {
            let entry = entry?;
            link_tree(&entry.path(), &to.join(entry.file_name()))?;
        }
        fs::set_permissions(to, meta.permissions())
    } else if meta.file_type().is_symlink() {
        std::os::unix::fs::symlink(fs::read_link(from)?, to)
    } else {
        fs::hard_link(from, to).or_else(|_| fs::copy(from, to).map(|_| ()))
    }
}

/// Flushes the files and folders under `dir` to disk, so that a crash of the machine after
/// the exchange cannot leave empty files in the new folder.
fn sync_tree(dir: &Path) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_dir() {
            sync_tree(&entry.path())?;
        } else if entry.file_type()?.is_file() {
            File::open(entry.path())?.sync_all()?;
        }
    }
    File::open(dir)?.sync_all()
}

/// Puts `staging` at `target`: a plain rename when `target` does not exist, otherwise one
/// atomic exchange (`renameat2(RENAME_EXCHANGE)`, Linux ≥ 3.15 on the usual file systems),
/// after which `staging` holds the old folder. Where the exchange is not supported, the old
/// folder is renamed aside (`.NAME.old-PID`) and the new one renamed in: a kill between the
/// two renames leaves `out` missing and the old folder aside, and the next run into `out`
/// puts it back ([`OutputFolder::begin`]).
fn put_in_place(staging: &Path, target: &Path) -> Result<(), OutputError> {
    if !target.exists() {
        return at(target, fs::rename(staging, target));
    }
    match exchange(staging, target) {
        Ok(()) => Ok(()),
        Err(e) if matches!(e.raw_os_error(), Some(libc::EINVAL | libc::ENOSYS | libc::ENOTSUP)) => {
            let name = target.file_name().unwrap_or_default().to_string_lossy();
            let aside = target.with_file_name(format!(".{name}.old-{}", std::process::id()));
            at(target, fs::rename(target, &aside))?;
            at(target, fs::rename(staging, target))?;
            at(&aside, fs::rename(&aside, staging))
        }
        Err(e) => at(target, Err(e)),
    }
}

/// Exchanges the folders `a` and `b` atomically.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| CString::new(p.as_os_str().as_bytes()).map_err(io::Error::other);
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two valid NUL-terminated paths; renameat2 reads them and touches no memory of ours.
    let r = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// No atomic exchange outside Linux: [`put_in_place`] falls back to two renames.
#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> io::Result<()> {
    Err(io::Error::from_raw_os_error(libc::ENOTSUP))
}

/// Which top-level entries of a result folder each command wrote ([`MANIFEST`]).
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct Manifest {
    outputs: BTreeMap<String, Vec<String>>,
}

impl Manifest {
    /// The manifest at `path`; an empty one when there is none or it cannot be read (then
    /// every old entry is kept).
    fn read(path: &Path) -> Self {
        fs::read_to_string(path)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default()
    }

    fn write(&self, path: &Path) -> Result<(), OutputError> {
        let json = serde_json::to_string_pretty(self).map_err(io::Error::other);
        at(path, json.and_then(|j| fs::write(path, j + "\n")))
    }
}

/// The lock of an output folder: `<out>.lock`, held with `flock` for the life of the run.
#[derive(Debug)]
struct Lock {
    path: PathBuf,
    /// The open lock file, which holds the `flock`.
    file: File,
    /// The holder named in a lock file left by a run that ended without removing it.
    stale: Option<String>,
}

impl Lock {
    /// Takes the lock at `path`, writing this run into it; refuses while another process
    /// holds it.
    fn take(path: &Path, out: &Path) -> Result<Self, OutputError> {
        loop {
            let mut file = at(
                path,
                OpenOptions::new()
                    .read(true)
                    .write(true)
                    .create(true)
                    .truncate(false)
                    .open(path),
            )?;
            // SAFETY: flock on a descriptor we own.
            if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
                let e = io::Error::last_os_error();
                if e.raw_os_error() != Some(libc::EWOULDBLOCK) {
                    return at(path, Err(e));
                }
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(OutputError::Locked {
                    out: out.to_path_buf(),
                    holder: holder(&text),
                    lock: path.to_path_buf(),
                });
            }
            // The holder removes the file before it lets go: a lock taken on a removed file
            // is no lock; open the path again.
            let same = fs::metadata(path)
                .ok()
                .zip(file.metadata().ok())
                .is_some_and(|(p, f)| (p.dev(), p.ino()) == (f.dev(), f.ino()));
            if !same {
                continue;
            }
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            if !text.is_empty() && !text.starts_with(LOCK_MARK) {
                return Err(OutputError::Unusable {
                    out: out.to_path_buf(),
                    why: format!("{} exists and is not a czm-fit lock", path.display()),
                });
            }
            let stale = (!text.is_empty()).then(|| holder(&text));
            let started = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
            let me = format!(
                "{LOCK_MARK}\npid={}\nhost={}\nstarted={started}\ncommand={}\n",
                std::process::id(),
                host_name(),
                std::env::args().collect::<Vec<_>>().join(" ")
            );
            at(path, file.set_len(0))?;
            at(path, file.rewind())?;
            at(path, file.write_all(me.as_bytes()))?;
            return Ok(Lock {
                path: path.to_path_buf(),
                file,
                stale,
            });
        }
    }
}

impl Drop for Lock {
    /// Removes the lock file, then lets go of the lock: a run that opened the file before
    /// the removal finds it removed and opens the path again ([`Lock::take`]).
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
        // SAFETY: flock on the descriptor we own.
        unsafe { libc::flock(self.file.as_raw_fd(), libc::LOCK_UN) };
    }
}

/// "pid 123 on host, `czm-fit …`, since 42 s" from the text of a lock file.
fn holder(text: &str) -> String {
    let field = |k: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(k).and_then(|v| v.strip_prefix('=')))
            .unwrap_or("?")
    };
    let now = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let since = field("started")
        .parse::<u64>()
        .map_or("?".to_string(), |s| now.saturating_sub(s).to_string());
    format!(
        "pid {} on {}, `{}`, since {since} s",
        field("pid"),
        field("host"),
        field("command")
    )
}

/// This machine's name.
fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most buf.len() bytes into buf.
    let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    if r == 0 {
        String::from_utf8_lossy(&buf[..end]).into_owned()
    } else {
        "?".into()
    }
}

/// The staging folders and locks of the open output folders, for the interrupt cleanup.
/// Held by [`OutputFolder::commit`] from the first link to the removal of the old folder,
/// so that an interrupt never removes a staging folder while it is being put in place.
#[derive(Default)]
struct Active(Vec<(PathBuf, PathBuf)>);

impl Active {
    fn push(&mut self, staging: PathBuf, lock: PathBuf) {
        self.0.push((staging, lock));
    }

    fn remove(&mut self, staging: &Path) {
        self.0.retain(|(s, _)| s != staging);
    }
}

static ACTIVE: Mutex<Active> = Mutex::new(Active(Vec::new()));

fn active() -> std::sync::MutexGuard<'static, Active> {
    ACTIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Makes SIGINT and SIGTERM remove the staging folders and locks of the open output folders
/// and end the process with 128 + the signal (130 for Ctrl-C); `out` stays as it was, or is
/// the new folder when the signal came during a commit (which finishes first). Without it
/// the leftovers are removed by the next run into the same folder.
///
/// # Errors
/// The handler cannot be installed.
pub fn clean_up_on_interrupt() -> io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let guard = active();
            for (staging, lock) in &guard.0 {
                let _ = fs::remove_dir_all(staging);
                let _ = fs::remove_file(lock);
            }
            std::process::exit(128 + signal);
        }
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder for one test, removed at the end.
    struct Scratch(PathBuf);

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn scratch(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("czm-fit-output-folder-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// The entries of `dir` (names, sorted), the manifest left out.
    fn listing(dir: &Path) -> Vec<String> {
        entry_names(dir)
            .unwrap()
            .into_iter()
            .filter(|n| n != MANIFEST)
            .collect()
    }

    /// One run of `command` writing `files` (name, contents) into `out`, committed.
    fn run(out: &Path, command: &str, files: &[(&str, &str)]) {
        let folder = OutputFolder::begin(out, command, &[]).unwrap();
        for (name, text) in files {
            fs::write(folder.path().join(name), text).unwrap();
        }
        folder.commit().unwrap();
    }

    #[test]
    fn a_commit_into_a_missing_folder_creates_it_with_its_parents_and_leaves_nothing_beside() {
        let s = scratch("missing");
        let out = s.0.join("results/fit");
        let folder = OutputFolder::begin(&out, "fit", &[]).unwrap();
        assert!(!out.exists(), "nothing in place before the commit");
        assert!(folder.path().starts_with(s.0.join("results")) && folder.path().is_dir());
        assert!(s.0.join("results/fit.lock").is_file());
        fs::write(folder.path().join("fit.json"), "{}").unwrap();
        assert_eq!(folder.shown(&folder.path().join("fit.json")), out.join("fit.json"));
        folder.commit().unwrap();
        assert_eq!(listing(&out), ["fit.json"]);
        assert_eq!(listing(&s.0.join("results")), ["fit"], "no staging folder, no lock");
    }

    #[test]
    fn a_commit_replaces_the_commands_old_outputs_and_keeps_everything_else() {
        let s = scratch("existing");
        let out = s.0.join("out");
        run(&out, "reduce", &[("summary.json", "old"), ("locus.png", "old")]);
        fs::write(out.join("stdout.txt"), "mine").unwrap();
        run(&out, "other", &[("other.csv", "other")]);
        run(&out, "reduce", &[("summary.json", "new")]);
        assert_eq!(listing(&out), ["other.csv", "stdout.txt", "summary.json"]);
        assert_eq!(fs::read_to_string(out.join("summary.json")).unwrap(), "new");
        assert_eq!(fs::read_to_string(out.join("stdout.txt")).unwrap(), "mine");
        assert_eq!(listing(&s.0), ["out"]);
        let m = Manifest::read(&out.join(MANIFEST));
        assert_eq!(m.outputs["reduce"], ["summary.json"]);
        assert_eq!(m.outputs["other"], ["other.csv"]);
    }

    /// A failure's report joins the last successful run's outputs without replacing them,
    /// replaces the report of an earlier failure, and goes with the next successful run.
    #[test]
    fn a_failure_report_keeps_the_last_results_until_a_run_succeeds() {
        let s = scratch("failure");
        let out = s.0.join("out");
        let fail = |report: &str| {
            let folder = OutputFolder::begin(&out, "fit", &[]).unwrap();
            fs::create_dir(folder.path().join("failed")).unwrap();
            fs::write(folder.path().join("failed/design.csv"), report).unwrap();
            folder.commit_failure().unwrap();
        };
        run(&out, "fit", &[("fit.json", "good"), ("curves.csv", "good")]);
        fail("first");
        fail("second");
        assert_eq!(listing(&out), ["curves.csv", "failed", "fit.json"]);
        assert_eq!(fs::read_to_string(out.join("fit.json")).unwrap(), "good");
        assert_eq!(fs::read_to_string(out.join("failed/design.csv")).unwrap(), "second");
        run(&out, "fit", &[("fit.json", "new")]);
        assert_eq!(listing(&out), ["fit.json"], "the success drops the failure's report");
        assert_eq!(listing(&s.0), ["out"]);
    }

    #[test]
    fn a_folder_dropped_without_commit_leaves_the_old_folder_and_no_leftovers() {
        let s = scratch("dropped");
        let out = s.0.join("out");
        run(&out, "fit", &[("fit.json", "old")]);
        {
            let folder = OutputFolder::begin(&out, "fit", &[]).unwrap();
            fs::write(folder.path().join("fit.json"), "half").unwrap();
        }
        assert_eq!(fs::read_to_string(out.join("fit.json")).unwrap(), "old");
        assert_eq!(listing(&s.0), ["out"]);
        // Folders created for a run that commits nothing go again.
        drop(OutputFolder::begin(&s.0.join("a/b/out"), "fit", &[]).unwrap());
        assert_eq!(listing(&s.0), ["out"]);
    }

    #[test]
    fn a_second_run_into_a_locked_folder_refuses_naming_the_holder() {
        let s = scratch("locked");
        let out = s.0.join("out");
        let first = OutputFolder::begin(&out, "fit", &[]).unwrap();
        let e = OutputFolder::begin(&out, "fit", &[]).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, OutputError::Locked { .. }), "{text}");
        assert!(
            text.contains(&format!("pid {}", std::process::id())) && text.contains("out.lock"),
            "{text}"
        );
        drop(first);
        OutputFolder::begin(&out, "fit", &[]).unwrap().commit().unwrap();
    }

    #[test]
    fn the_leftovers_of_a_killed_run_are_taken_over_and_removed_with_a_note() {
        let s = scratch("stale");
        let out = s.0.join("out");
        run(&out, "fit", &[("fit.json", "old")]);
        // What a SIGKILL leaves: the lock file (no longer held) and the staging folder.
        fs::write(
            s.0.join("out.lock"),
            format!("{LOCK_MARK}\npid=999999\nhost=h\nstarted=0\ncommand=czm-fit --exp x\n"),
        )
        .unwrap();
        fs::create_dir(s.0.join(".out.partial-999999")).unwrap();
        fs::write(s.0.join(".out.partial-999999/fit.json"), "").unwrap();
        let folder = OutputFolder::begin(&out, "fit", &[]).unwrap();
        let notes = folder.notes().join("\n");
        assert!(
            notes.contains("pid 999999") && notes.contains("czm-fit --exp x"),
            "{notes}"
        );
        assert!(notes.contains(".out.partial-999999"), "{notes}");
        fs::write(folder.path().join("fit.json"), "new").unwrap();
        folder.commit().unwrap();
        assert_eq!(fs::read_to_string(out.join("fit.json")).unwrap(), "new");
        assert_eq!(listing(&s.0), ["out"]);
    }

    #[test]
    fn a_folder_set_aside_by_the_fallback_is_put_back_when_out_is_missing() {
        let s = scratch("aside");
        let out = s.0.join("out");
        run(&out, "fit", &[("fit.json", "old")]);
        fs::rename(&out, s.0.join(".out.old-999999")).unwrap();
        let folder = OutputFolder::begin(&out, "fit", &[]).unwrap();
        assert!(folder.notes()[0].contains("restored"), "{:?}", folder.notes());
        drop(folder);
        assert_eq!(fs::read_to_string(out.join("fit.json")).unwrap(), "old");
    }

    #[test]
    fn an_out_holding_an_input_or_being_a_file_is_refused_before_anything_is_made() {
        let s = scratch("inputs");
        let d = s.0.join("d");
        fs::create_dir(&d).unwrap();
        fs::write(d.join("curves.csv"), "record").unwrap();
        for out in [d.clone(), s.0.clone(), d.join(".")] {
            let e = OutputFolder::begin(&out, "fit", &[&d.join("curves.csv")]).unwrap_err();
            assert!(matches!(e, OutputError::HoldsInput { .. }), "{e}");
            assert!(e.to_string().contains("curves.csv"), "{e}");
        }
        let e = OutputFolder::begin(&d.join("curves.csv"), "fit", &[]).unwrap_err();
        assert!(matches!(e, OutputError::NotAFolder { .. }), "{e}");
        assert_eq!(listing(&s.0), ["d"]);
        assert_eq!(listing(&d), ["curves.csv"]);
        // A sibling folder whose name starts like the input's is not its parent.
        OutputFolder::begin(&s.0.join("d2"), "fit", &[&d.join("curves.csv")]).unwrap();
    }

    #[test]
    fn a_foreign_file_named_like_the_lock_is_not_overwritten() {
        let s = scratch("foreign-lock");
        fs::write(s.0.join("out.lock"), "my notes").unwrap();
        let e = OutputFolder::begin(&s.0.join("out"), "fit", &[]).unwrap_err();
        assert!(e.to_string().contains("not a czm-fit lock"), "{e}");
        assert_eq!(fs::read_to_string(s.0.join("out.lock")).unwrap(), "my notes");
    }

    #[test]
    fn the_exchange_swaps_two_folders() {
        let s = scratch("exchange");
        let (a, b) = (s.0.join("a"), s.0.join("b"));
        fs::create_dir(&a).unwrap();
        fs::create_dir(&b).unwrap();
        fs::write(a.join("x"), "a").unwrap();
        exchange(&a, &b).unwrap();
        assert!(b.join("x").is_file() && !a.join("x").exists());
    }
}
