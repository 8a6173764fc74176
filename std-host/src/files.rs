//! File output that never leaves a half-written file where a good one was.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Writes `bytes` to a temporary file next to `path`, syncs it and renames it into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// An exclusive lock on a run directory (`RUN/.lock`), held for the life of a `train`
/// process: a second `train` on the same directory is refused while the first runs. The
/// operating system drops the lock when the process ends, however it ends, so a crash
/// leaves nothing that blocks a resume.
pub struct RunLock {
    _file: std::fs::File,
}

/// Takes the lock of run directory `dir` (which must exist), or says who holds it.
pub fn lock_run_dir(dir: &Path) -> Result<RunLock> {
    let p = dir.join(".lock");
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(&p)
        .map_err(Error::io("open", &p))?;
    if !try_lock(&file) {
        let holder = std::fs::read_to_string(&p).unwrap_or_default();
        return Err(Error::Usage(format!(
            "run directory {} is in use by another train process{}; wait for it to end or \
             use another --run-dir",
            dir.display(),
            match holder.trim() {
                "" => String::new(),
                pid => format!(" (PID {pid})"),
            }
        )));
    }
    // Who holds it, for the message above (the lock itself is what counts).
    let _ = file.set_len(0);
    let _ = writeln!(file, "{}", std::process::id());
    Ok(RunLock { _file: file })
}

#[cfg(unix)]
fn try_lock(file: &std::fs::File) -> bool {
    use std::os::unix::io::AsRawFd;
    // SAFETY: flock only reads the descriptor number, which `file` keeps open.
    unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) == 0 }
}

#[cfg(not(unix))]
fn try_lock(_: &std::fs::File) -> bool {
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_directory_is_locked_until_its_holder_goes() {
        let d = std::env::temp_dir().join(format!("std-host-lock-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let first = lock_run_dir(&d).unwrap();
        let e = lock_run_dir(&d).err().unwrap().report();
        assert!(e.contains("in use by another train process"), "{e}");
        assert!(e.contains(&format!("PID {}", std::process::id())), "{e}");
        drop(first);
        // Gone (as after a crash): the next one takes it.
        let _again = lock_run_dir(&d).unwrap();
        let _ = std::fs::remove_dir_all(&d);
    }
}
