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
/// and renames it into place. Dropped without a commit, the temporary file is removed.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<Self, FormatError> {
        let tmp = temporary_path(path);
        let file = File::create(&tmp).map_err(io_error(path))?;
        Ok(Self { path: path.to_path_buf(), tmp, file: Some(BufWriter::new(file)) })
    }

    /// Flush, fsync and rename into place.
    pub fn commit(mut self) -> Result<(), FormatError> {
        let file = self.file.take().expect("an uncommitted file");
        let file = file.into_inner().map_err(|e| io_error(&self.path)(e.into_error()))?;
        file.sync_all().map_err(io_error(&self.path))?;
        drop(file);
        commit_temporary(&self.tmp, &self.path)
    }

    pub fn path(&self) -> &Path {
        &self.path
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
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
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

/// Whether process `pid` is alive on this host.
fn process_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        // SAFETY: kill with signal 0 sends nothing; it only checks that the process exists.
        let r = unsafe { libc::kill(pid as libc::pid_t, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "unknown-host".into())
}

/// A run directory owned by this process: the lock is released when this is dropped.
#[derive(Debug)]
pub struct RunDirectory {
    dir: PathBuf,
    lock: PathBuf,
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
    /// - another live process holding the lock is refused, naming its PID and host (a lock left by
    ///   a process that no longer exists on this host is taken over);
    /// - files the run does not write are refused unless `force`, naming them;
    /// - `own_names` present from an earlier run are refused unless `resume` (for the
    ///   `resumable` ones, i.e. the checkpoint) or `force`; the stale ones are then removed before
    ///   the run starts, the resumable ones kept when resuming.
    pub fn claim(
        dir: &Path,
        own_names: &[&str],
        resumable: &[&str],
        options: ClaimOptions,
    ) -> Result<Self, FormatError> {
        if dir.exists() && !dir.is_dir() {
            return Err(refused(dir, "exists and is not a directory: choose a directory for --out".into()));
        }
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let lock = dir.join(LOCK_FILE);
        let me = format!("pid={} host={}\n", std::process::id(), host_name());
        let mut taken_over = false;
        loop {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&lock) {
                Ok(mut f) => {
                    f.write_all(me.as_bytes()).map_err(io_error(&lock))?;
                    f.sync_all().map_err(io_error(&lock))?;
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && !taken_over => {
                    let holder = std::fs::read_to_string(&lock).unwrap_or_default();
                    let field =
                        |k: &str| holder.split_whitespace().find_map(|kv| kv.strip_prefix(k).map(str::to_string));
                    let pid = field("pid=").and_then(|p| p.parse::<u32>().ok());
                    let host = field("host=").unwrap_or_default();
                    match pid {
                        Some(pid) if host == host_name() && !process_alive(pid) => {
                            // left by a process that was killed: take it over
                            let _ = std::fs::remove_file(&lock);
                            taken_over = true;
                        }
                        _ => {
                            return Err(refused(
                                dir,
                                format!(
                                "in use by another run ({}; lock file {}): wait for it to finish, or remove the lock \
                                     file if that process is gone",
                                holder.trim(),
                                lock.display()
                            ),
                            ))
                        }
                    }
                }
                Err(e) => return Err(io_error(&lock)(e)),
            }
        }
        let claimed = Self { dir: dir.to_path_buf(), lock };
        let mut foreign = Vec::new();
        let mut stale = Vec::new();
        for entry in std::fs::read_dir(dir).map_err(io_error(dir))? {
            let name = entry.map_err(io_error(dir))?.file_name().to_string_lossy().into_owned();
            if name == LOCK_FILE || (name.starts_with('.') && name.contains(".tmp")) {
                continue; // ours, or a temporary file of a killed run
            }
            if !own_names.contains(&name.as_str()) {
                foreign.push(name);
            } else if !(options.resume && resumable.contains(&name.as_str())) {
                stale.push(name);
            }
        }
        foreign.sort();
        stale.sort();
        if !options.force && !foreign.is_empty() {
            return Err(refused(
                dir,
                format!(
                    "holds files this run does not write ({}): choose an empty or new directory, or pass --force \
                     (they are then left alone)",
                    foreign.join(", ")
                ),
            ));
        }
        if !options.force && !stale.is_empty() {
            let hint = if stale.iter().any(|s| resumable.contains(&s.as_str())) {
                "pass --resume to continue that run, --force to start afresh, or choose another directory"
            } else {
                "pass --force to replace them, or choose another directory"
            };
            return Err(refused(dir, format!("holds the outputs of an earlier run ({}): {hint}", stale.join(", "))));
        }
        for name in &stale {
            let p = dir.join(name);
            let removed = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
            removed.map_err(io_error(&p))?;
        }
        Ok(claimed)
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl Drop for RunDirectory {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.lock);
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
        assert!(!d.join(LOCK_FILE).exists());
        // a lock left by a dead process is taken over
        std::fs::write(d.join(LOCK_FILE), format!("pid={} host={}\n", u32::MAX - 7, host_name())).unwrap();
        drop(RunDirectory::claim(&d, &own, &[], opts).unwrap());
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        let e = RunDirectory::claim(&d, &own, &[], opts).unwrap_err().to_string();
        assert!(e.contains("notes.txt") && e.contains("--force"), "{e}");
        std::fs::write(d.join("results.csv"), "stale").unwrap();
        std::fs::write(d.join("checkpoint.ckpt"), "ck").unwrap();
        let forced = ClaimOptions { resume: true, force: true };
        drop(RunDirectory::claim(&d, &own, &["checkpoint.ckpt"], forced).unwrap());
        assert!(!d.join("results.csv").exists(), "stale output removed");
        assert!(d.join("checkpoint.ckpt").exists() && d.join("notes.txt").exists());
    }
}
