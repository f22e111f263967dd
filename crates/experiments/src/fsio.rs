//! The ground floor of file output: atomic writes, one run per folder, and the clean-up of
//! what killed runs left behind. Nothing here knows what the files hold.

use std::path::{Path, PathBuf};

use crate::ExperimentError;

/// The marker of this crate's temporary files: `<file>.tmp<pid>-<n>`.
const TMP_MARK: &str = ".tmp";

/// Write `bytes` to `path` atomically: a temporary file in the same folder whose name is unique
/// to this writer (process id and a per-process counter), then a rename, so that an interrupted
/// run never leaves a half-written file and two writers never share a temporary.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExperimentError> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let io = |source| ExperimentError::Io { path: path.to_path_buf(), source };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!("{TMP_MARK}{}-{n}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|source| ExperimentError::Io { path: tmp.clone(), source })?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Whether `name` is one of [`write_atomic`]'s temporaries (`<file>.tmp<pid>-<n>`) — or the
/// checkpoint temporaries of `microbot-rl`, which follow the same pattern.
fn is_temporary(name: &str) -> bool {
    name.rsplit_once(TMP_MARK).is_some_and(|(stem, tail)| {
        !stem.is_empty()
            && tail.split_once('-').is_some_and(|(pid, n)| {
                !pid.is_empty() && !n.is_empty() && pid.bytes().chain(n.bytes()).all(|b| b.is_ascii_digit())
            })
    })
}

/// Exclusive use of an output folder for the life of the returned guard: an OS file lock on
/// `dir/.microbot.lock`, released by the OS when the process ends however it ends (a kill -9
/// leaves no stale lock). A second run into the same folder is refused while the first holds
/// it. With the lock held, the temporaries left in the folder by killed runs are removed.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("microbot-lock-doc-{}", std::process::id()));
/// let guard = experiments::fsio::lock_folder(&dir).unwrap();
/// let second = experiments::fsio::lock_folder(&dir).unwrap_err();
/// assert!(second.to_string().contains("another microbot run"));
/// drop(guard);
/// assert!(experiments::fsio::lock_folder(&dir).is_ok());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn lock_folder(dir: &Path) -> Result<std::fs::File, ExperimentError> {
    std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io { path: dir.to_path_buf(), source })?;
    let path = dir.join(".microbot.lock");
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(ExperimentError::FolderBusy { dir: dir.to_path_buf(), lock: path });
        }
        Err(std::fs::TryLockError::Error(source)) => return Err(ExperimentError::Io { path, source }),
    }
    remove_temporaries(dir)?;
    Ok(file)
}

/// Remove the temporaries of killed writers from `dir` and the folders below it.
fn remove_temporaries(dir: &Path) -> Result<(), ExperimentError> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            remove_temporaries(&path)?;
        } else if entry.file_name().to_str().is_some_and(is_temporary) {
            tracing::info!(file = %path.display(), "removing a temporary left by an interrupted run");
            std::fs::remove_file(&path).map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
        }
    }
    Ok(())
}
