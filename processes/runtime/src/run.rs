//! Run isolation: a run id names every iceoryx2 resource of a run, and cleaning up removes them.

use std::path::{Path, PathBuf};

/// Where the iceoryx2 resources of every run live, one folder per run below it. Shared memory
/// goes to `/dev/shm` (the platform's place for it) with the run's prefix.
pub const ICEORYX_ROOT: &str = "/tmp/iceoryx2/auv";
const SHM_DIR: &str = "/dev/shm";
const MAX_RUN_ID_LEN: usize = 48;

/// The name of one run: letters, digits, `-` and `_`, at most 48 characters.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RunId(String);

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunIdError {
    #[error("a run id must not be empty")]
    Empty,
    #[error("run id `{0}` is longer than {MAX_RUN_ID_LEN} characters")]
    TooLong(String),
    #[error("run id `{0}` may hold only letters, digits, '-' and '_'")]
    BadCharacter(String),
}

impl RunId {
    pub fn new(id: &str) -> Result<RunId, RunIdError> {
        if id.is_empty() {
            return Err(RunIdError::Empty);
        }
        if id.len() > MAX_RUN_ID_LEN {
            return Err(RunIdError::TooLong(id.to_string()));
        }
        if !id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(RunIdError::BadCharacter(id.to_string()));
        }
        Ok(RunId(id.to_string()))
    }

    /// A fresh id from the process id and the clock, unique on this machine.
    pub fn generate() -> RunId {
        let nanos = crate::clock::monotonic_ns();
        RunId(format!("{}-{:x}", std::process::id(), nanos))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The prefix of every file name iceoryx2 creates for this run.
    pub fn prefix(&self) -> String {
        format!("auv_{}_", self.0)
    }

    /// The iceoryx2 root folder of this run.
    pub fn root(&self) -> PathBuf {
        Path::new(ICEORYX_ROOT).join(&self.0)
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The iceoryx2 configuration of a run: defaults (no configuration file is read, so the
/// machine's settings cannot change a run), the run's prefix and root folder.
pub fn iceoryx_config(run: &RunId) -> Result<iceoryx2::config::Config, crate::RuntimeError> {
    use iceoryx2::prelude::{FileName, Path as IoxPath, SemanticString};
    let mut config = iceoryx2::config::Config::default();
    let root = format!("{}/", run.root().display());
    let root = IoxPath::new(root.as_bytes())
        .map_err(|e| crate::RuntimeError::Setup(format!("root path {root}: {e:?}")))?;
    config.global.set_root_path(&root);
    let prefix = run.prefix();
    config.global.prefix = FileName::new(prefix.as_bytes())
        .map_err(|e| crate::RuntimeError::Setup(format!("prefix {prefix}: {e:?}")))?;
    Ok(config)
}

/// What [`cleanup_run`] removed.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct CleanupReport {
    pub shm_files: usize,
    pub root_entries: usize,
}

/// Removes every resource of `run`: its shared memory in `/dev/shm` and its iceoryx2 root
/// folder. Safe to call when nothing is left, and after processes were killed.
pub fn cleanup_run(run: &RunId) -> std::io::Result<CleanupReport> {
    let mut report = CleanupReport::default();
    let prefix = run.prefix();
    match std::fs::read_dir(SHM_DIR) {
        Ok(entries) => {
            for entry in entries.flatten() {
                if entry.file_name().to_string_lossy().starts_with(&prefix) {
                    remove_if_present(&entry.path())?;
                    report.shm_files += 1;
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    let root = run.root();
    if root.exists() {
        report.root_entries = count_entries(&root);
        std::fs::remove_dir_all(&root)?;
    }
    Ok(report)
}

fn remove_if_present(path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

fn count_entries(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| {
                    if e.path().is_dir() {
                        1 + count_entries(&e.path())
                    } else {
                        1
                    }
                })
                .sum()
        })
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(id: &str, expected: Result<&str, RunIdError>) {
        let got = RunId::new(id);
        assert_eq!(
            got.as_ref().map(RunId::as_str),
            expected.as_ref().copied(),
            "{id}"
        );
    }

    #[test]
    fn run_ids() {
        check("fig17-a_1", Ok("fig17-a_1"));
        check("", Err(RunIdError::Empty));
        check("a/b", Err(RunIdError::BadCharacter("a/b".into())));
        check("../x", Err(RunIdError::BadCharacter("../x".into())));
        let long = "x".repeat(49);
        check(&long, Err(RunIdError::TooLong(long.clone())));
        assert_ne!(RunId::generate(), RunId::generate());
    }
}
