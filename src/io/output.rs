//! The one way fitfactor opens outputs, so that nothing a user owns is lost:
//!
//! - [`AtomicFile`]: every output is written under a temporary name beside its destination and
//!   renamed over it only when complete (a crash, a closed pipe or a full disk leaves the old file
//!   or nothing, never half a file).
//! - [`refuse_overwriting_inputs`]: an output that is one of the run's inputs (the same file, by
//!   device and inode, whatever the path spelling) is refused before any work starts.
//! - [`RunDirectory::claim`]: a run directory is locked while a run owns it (a lock file naming the
//!   holder's PID and host), refuses files it did not write unless forced, and drops stale outputs
//!   of an earlier run before the new one starts, so a report never shows them.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::FormatError;

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> FormatError + '_ {
    move |source| FormatError::Io { path: path.display().to_string(), source }
}

fn refused(path: &Path, message: String) -> FormatError {
    FormatError::Invalid { path: path.display().to_string(), message }
}

/// The temporary name an output is written under: hidden, beside `path` (same file system, so the
/// rename is atomic), with this process's ID, and keeping `path`'s extension (plot backends choose
/// the format by it).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp{}{ext}", std::process::id()))
}

/// Rename a finished temporary file over `path` and make the rename durable.
pub fn commit_temporary(tmp: &Path, path: &Path) -> Result<(), FormatError> {
    std::fs::rename(tmp, path).map_err(io_error(path))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// An output file being written: bytes go to [`temporary_path`]; [`AtomicFile::commit`] fsyncs
/// and renames it into place. Dropped without a commit, the temporary file is removed. A symbolic
/// link is followed (its target is replaced, the link kept); a destination that exists and is not
/// a regular file (`/dev/stdout`, a FIFO) is written directly, as nothing there can be half-replaced.
pub struct AtomicFile {
    path: PathBuf,
    /// `None`: writing straight to `path` (not a regular file).
    tmp: Option<PathBuf>,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<Self, FormatError> {
        let target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => path.canonicalize().unwrap_or_else(|_| path.to_path_buf()),
            _ => path.to_path_buf(),
        };
        if std::fs::metadata(&target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
            let file = std::fs::OpenOptions::new().write(true).open(&target).map_err(io_error(path))?;
            return Ok(Self { path: target, tmp: None, file: Some(BufWriter::new(file)) });
        }
        let tmp = temporary_path(&target);
        let file = File::create(&tmp).map_err(io_error(path))?;
        Ok(Self { path: target, tmp: Some(tmp), file: Some(BufWriter::new(file)) })
    }

    /// Flush, fsync and rename into place.
    pub fn commit(mut self) -> Result<(), FormatError> {
        let file = self.file.take().expect("an uncommitted file");
        let file = file.into_inner().map_err(|e| io_error(&self.path)(e.into_error()))?;
        match self.tmp.take() {
            Some(tmp) => {
                file.sync_all().map_err(io_error(&self.path))?;
                drop(file);
                commit_temporary(&tmp, &self.path)
            }
            None => Ok(()),
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("an uncommitted file").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("an uncommitted file").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let (Some(_), Some(tmp)) = (self.file.take(), &self.tmp) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(io_error(path))?;
    f.commit()
}

/// Whether two paths name the same existing file (device and inode on Unix; canonical paths
/// elsewhere).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Refuse `output` when it is one of `inputs` (or, for a directory output, when an input lies
/// inside it under one of the names the run writes, `written_names`).
pub fn refuse_overwriting_inputs(output: &Path, written_names: &[&str], inputs: &[&Path]) -> Result<(), FormatError> {
    for input in inputs {
        if same_file(output, input) {
            return Err(refused(
                output,
                format!("this output is the input {}: choose another output", input.display()),
            ));
        }
        for name in written_names {
            let target = output.join(name);
            if same_file(&target, input) {
                return Err(refused(
                    &target,
                    format!("the run would write over its input {}: choose another output directory", input.display()),
                ));
            }
        }
    }
    Ok(())
}

/// The lock file of a run directory.
pub const LOCK_FILE: &str = "fitfactor.lock";

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "unknown-host".into())
}

/// Take an exclusive advisory lock on `file` without waiting (`flock`; the kernel releases it when
/// the process ends, however it ends). `Ok(false)`: another process holds it.
fn try_lock(file: &File) -> std::io::Result<bool> {
    #[cfg(unix)]
    {
        use std::os::unix::io::AsRawFd;
        // SAFETY: flock on a descriptor we own; no memory is passed.
        let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
        if r == 0 {
            return Ok(true);
        }
        let e = std::io::Error::last_os_error();
        if e.raw_os_error() == Some(libc::EWOULDBLOCK) {
            Ok(false)
        } else {
            Err(e)
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        Ok(true)
    }
}

/// A run directory owned by this process: the lock (an `flock` on [`LOCK_FILE`], which names the
/// holder's PID and host for the message a second run gets) is released when this is dropped, or
/// by the kernel when the process dies, SIGKILL included. The lock file itself stays.
#[derive(Debug)]
pub struct RunDirectory {
    _lock: File,
}

/// How a run means to use its directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClaimOptions {
    /// Continuing a run whose checkpoint is there.
    pub resume: bool,
    /// Replace fitfactor's own outputs and leave other files alone, instead of refusing.
    pub force: bool,
}

impl RunDirectory {
    /// Take `dir` (created if absent) for a run that writes the files `own_names`:
    /// - another live process holding the lock is refused, naming its PID and host (a process
    ///   that died, however, holds no lock: the kernel released it);
    /// - files the run does not write are refused unless `force`, naming them;
    /// - without `resume`, `own_names` present from an earlier run are refused unless `force`, and
    ///   then removed before the run starts (so no stale result outlives the new run's start);
    ///   when resuming nothing is removed: the checkpoint (one of `resumable`) is continued and the
    ///   other outputs are rewritten, atomically, when the run finishes.
    pub fn claim(
        dir: &Path,
        own_names: &[&str],
        resumable: &[&str],
        options: ClaimOptions,
    ) -> Result<Self, FormatError> {
        Self::claim_with(dir, &|n| own_names.contains(&n), &|n| resumable.contains(&n), options)
    }

    /// [`Self::claim`] with the run's own and resumable files given by predicates on the name.
    pub fn claim_with(
        dir: &Path,
        is_own: &dyn Fn(&str) -> bool,
        is_resumable: &dyn Fn(&str) -> bool,
        options: ClaimOptions,
    ) -> Result<Self, FormatError> {
        if dir.exists() && !dir.is_dir() {
            return Err(refused(dir, "exists and is not a directory: choose a directory for --out".into()));
        }
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let lock_path = dir.join(LOCK_FILE);
        let lock_existed = lock_path.exists();
        let mut lock = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(io_error(&lock_path))?;
        if !try_lock(&lock).map_err(io_error(&lock_path))? {
            let holder = std::fs::read_to_string(&lock_path).unwrap_or_default();
            let holder =
                if holder.trim().is_empty() { "another process".to_string() } else { holder.trim().to_string() };
            return Err(refused(
                dir,
                format!(
                    "in use by another run ({holder}; lock file {}): wait for it to finish or stop it",
                    lock_path.display()
                ),
            ));
        }
        lock.set_len(0).map_err(io_error(&lock_path))?;
        lock.write_all(format!("pid={} host={}\n", std::process::id(), host_name()).as_bytes())
            .map_err(io_error(&lock_path))?;
        let claimed = Self { _lock: lock };
        // a refused claim leaves no lock file behind in a directory that had none
        let refuse = |e: FormatError| {
            if !lock_existed {
                let _ = std::fs::remove_file(&lock_path);
            }
            Err(e)
        };
        let mut foreign = Vec::new();
        let mut stale = Vec::new();
        for entry in std::fs::read_dir(dir).map_err(io_error(dir))? {
            let name = entry.map_err(io_error(dir))?.file_name().to_string_lossy().into_owned();
            if name == LOCK_FILE || (name.starts_with('.') && name.contains(".tmp")) {
                continue; // ours, or a temporary file of a killed run
            }
            if !is_own(&name) {
                foreign.push(name);
            } else if !options.resume {
                stale.push(name);
            }
        }
        foreign.sort();
        stale.sort();
        if !options.force && !foreign.is_empty() {
            return refuse(refused(
                dir,
                format!(
                    "holds files this run does not write ({}): choose an empty or new directory, or pass --force \
                     (they are then left alone)",
                    foreign.join(", ")
                ),
            ));
        }
        if !options.force && !stale.is_empty() {
            let hint = if stale.iter().any(|s| is_resumable(s)) {
                "pass --resume to continue that run, --force to start afresh, or choose another directory"
            } else {
                "pass --force to replace them, or choose another directory"
            };
            return refuse(refused(dir, format!("holds the outputs of an earlier run ({}): {hint}", stale.join(", "))));
        }
        for name in &stale {
            let p = dir.join(name);
            let removed = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
            removed.map_err(io_error(&p))?;
        }
        Ok(claimed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ff-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_uncommitted_file_leaves_nothing() {
        let d = scratch("atomic");
        let p = d.join("a.txt");
        std::fs::write(&p, "old").unwrap();
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.write_all(b"new, half written").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "no temporary file left");
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    }

    #[test]
    fn inputs_are_found_whatever_the_spelling() {
        let d = scratch("inputs");
        let p = d.join("psd.txt");
        std::fs::write(&p, "1 1").unwrap();
        let other = d.join(".").join("psd.txt");
        assert!(refuse_overwriting_inputs(&other, &[], &[&p]).is_err());
        assert!(refuse_overwriting_inputs(&d, &["psd.txt"], &[&p]).is_err());
        assert!(refuse_overwriting_inputs(&d.join("new.txt"), &[], &[&p]).is_ok());
    }

    #[test]
    fn run_directories_lock_and_refuse_foreign_files() {
        let d = scratch("rundir");
        let opts = ClaimOptions { resume: false, force: false };
        let own = ["results.csv", "checkpoint.ckpt"];
        let held = RunDirectory::claim(&d, &own, &["checkpoint.ckpt"], opts).unwrap();
        let e = RunDirectory::claim(&d, &own, &["checkpoint.ckpt"], opts).unwrap_err().to_string();
        assert!(e.contains(&format!("pid={}", std::process::id())), "{e}");
        drop(held);
        // released: the next run takes it (a lock file left behind holds no lock)
        drop(RunDirectory::claim(&d, &own, &[], opts).unwrap());
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        let e = RunDirectory::claim(&d, &own, &[], opts).unwrap_err().to_string();
        assert!(e.contains("notes.txt") && e.contains("--force"), "{e}");
        std::fs::write(d.join("results.csv"), "stale").unwrap();
        std::fs::write(d.join("checkpoint.ckpt"), "ck").unwrap();
        let e = RunDirectory::claim(&d, &own, &[], ClaimOptions { resume: false, force: true });
        drop(e.unwrap());
        assert!(!d.join("results.csv").exists() && !d.join("checkpoint.ckpt").exists(), "stale outputs removed");
        assert!(d.join("notes.txt").exists(), "other files kept");
        // resuming removes nothing and refuses nothing of its own
        std::fs::write(d.join("results.csv"), "earlier").unwrap();
        std::fs::write(d.join("checkpoint.ckpt"), "ck").unwrap();
        let resume = ClaimOptions { resume: true, force: true };
        drop(RunDirectory::claim(&d, &own, &["checkpoint.ckpt"], resume).unwrap());
        assert!(d.join("results.csv").exists() && d.join("checkpoint.ckpt").exists());
    }
}
