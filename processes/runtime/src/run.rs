//! Run isolation: a run id names every iceoryx2 resource of a run, and cleaning up removes them.

use std::path::{Path, PathBuf};

/// The folders holding every user's runs: `/dev/shm/auv-iceoryx2-<uid>`, one per user, created
/// owner-only. Shared memory goes to `/dev/shm` too (the platform's place for it) with the
/// run's prefix. The folder is in memory because iceoryx2 fsyncs every file it writes there (a
/// node's, a service's static storage): on a disk that other work kept busy, a logger starting
/// its node was seen blocked in that fsync (`ext4_sync_file`) for over a second; on tmpfs an
/// fsync does not wait for a disk.
pub const ICEORYX_ROOT_PREFIX: &str = "/dev/shm/auv-iceoryx2-";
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
        iceoryx_root().join(&self.0)
    }
}

/// The folder holding this user's runs, one folder per run below it: `/dev/shm/auv-iceoryx2-<uid>`
/// for the effective user, so that users never share (or fight over) a folder.
pub fn iceoryx_root() -> PathBuf {
    iceoryx_root_of(rustix::process::geteuid().as_raw())
}

/// The folder holding the runs of user `uid`.
pub fn iceoryx_root_of(uid: u32) -> PathBuf {
    PathBuf::from(format!("{ICEORYX_ROOT_PREFIX}{uid}"))
}

/// Why this user's root folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum RootError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a directory (a symbolic link or a file stands in its place)")]
    NotADirectory { path: PathBuf },
    #[error("{path} belongs to user {owner}, not to this user ({me}): refusing to use it")]
    OtherOwner { path: PathBuf, owner: u32, me: u32 },
}

/// Creates this user's root folder owner-only (mode 700) when it is missing, and checks it
/// when it is there: a directory (not a link), owned by this user, closed to others (group
/// and others' access is taken away if it was given). Another user's folder in its place,
/// made to catch this user's runs, is refused.
pub fn ensure_iceoryx_root() -> Result<PathBuf, RootError> {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    const OWNER_ONLY: u32 = 0o700;
    let me = rustix::process::geteuid().as_raw();
    let path = iceoryx_root_of(me);
    let io = |source| RootError::Io {
        path: path.clone(),
        source,
    };
    match std::fs::DirBuilder::new().mode(OWNER_ONLY).create(&path) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(io(e)),
    }
    let meta = std::fs::symlink_metadata(&path).map_err(io)?;
    if !meta.file_type().is_dir() {
        return Err(RootError::NotADirectory { path });
    }
    if meta.uid() != me {
        return Err(RootError::OtherOwner {
            owner: meta.uid(),
            path,
            me,
        });
    }
    if meta.mode() & 0o077 != 0 {
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(OWNER_ONLY)).map_err(io)?;
    }
    Ok(path)
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Departed publishers of one topic whose unread samples a subscriber keeps.
const EXPIRED_CONNECTIONS: usize = 4;

/// The iceoryx2 configuration of a run: defaults (no configuration file is read, so the
/// machine's settings cannot change a run) but for the room kept for departed publishers, the
/// run's prefix and root folder.
pub fn iceoryx_config(run: &RunId) -> Result<iceoryx2::config::Config, crate::error::RuntimeError> {
    use iceoryx2::prelude::{FileName, Path as IoxPath, SemanticString};
    let mut config = iceoryx2::config::Config::default();
    let root = format!("{}/", run.root().display());
    let root = IoxPath::new(root.as_bytes())
        .map_err(|e| crate::error::RuntimeError::Setup(format!("root path {root}: {e:?}")))?;
    config.global.set_root_path(&root);
    let prefix = run.prefix();
    config.global.prefix = FileName::new(prefix.as_bytes())
        .map_err(|e| crate::error::RuntimeError::Setup(format!("prefix {prefix}: {e:?}")))?;
    // Each subscriber keeps room for this many departed publishers whose samples it has not
    // read yet; iceoryx2's default of 128 costs 460 kB of heap per subscriber, and a topic
    // here has one publisher, replaced only when its process is restarted.
    config
        .defaults
        .publish_subscribe
        .subscriber_expired_connection_buffer = EXPIRED_CONNECTIONS;
    Ok(config)
}

/// The file in a run's root folder that names the supervisor owning the run.
const OWNER_FILE: &str = "owner";

/// Marks `run` as owned by this process, so a later sweep can tell a live run from one whose
/// supervisor was killed.
pub fn claim_run(run: &RunId) -> Result<(), RootError> {
    ensure_iceoryx_root()?;
    let root = run.root();
    let io = |source| RootError::Io {
        path: root.clone(),
        source,
    };
    std::fs::create_dir_all(&root).map_err(io)?;
    let me = std::process::id();
    // Written beside and renamed into place: another supervisor's sweep, or a child checking
    // the run, never reads it half written (an empty owner file names no live process).
    let partial = root.join(format!("{OWNER_FILE}.{me}"));
    std::fs::write(
        &partial,
        format!("{me} {}\n", process_start_ticks(me).unwrap_or(0)),
    )
    .and_then(|()| std::fs::rename(&partial, root.join(OWNER_FILE)))
    .map_err(io)
}

/// True when `run` has been claimed by a supervisor that is still alive: the run exists.
pub fn run_is_alive(run: &RunId) -> bool {
    std::fs::read_to_string(run.root().join(OWNER_FILE))
        .ok()
        .and_then(|owner| parse_owner(&owner))
        .is_some_and(owner_alive)
}

/// True when the process `(pid, start ticks)` of an owner line is alive.
fn owner_alive((pid, ticks): (u32, u64)) -> bool {
    process_start_ticks(pid) == Some(ticks)
}

/// The pid and start ticks of an owner line `PID START_TICKS`.
fn parse_owner(owner: &str) -> Option<(u32, u64)> {
    let mut parts = owner.split_whitespace();
    let pid = parts.next()?.parse().ok()?;
    let ticks = parts.next()?.parse().ok()?;
    Some((pid, ticks))
}

/// Removes the files of every run whose owner is gone (a supervisor killed with SIGKILL leaves
/// its run's files behind); returns the runs it cleaned up. Runs of live supervisors, and
/// folders without an owner file that are younger than a minute (a run being set up), are
/// left alone.
pub fn sweep_stale_runs() -> Vec<RunId> {
    /// A run folder without an owner file older than this is left over from a crash.
    const UNCLAIMED_GRACE: std::time::Duration = std::time::Duration::from_secs(60);
    let Ok(entries) = std::fs::read_dir(iceoryx_root()) else {
        return Vec::new();
    };
    let mut cleaned = Vec::new();
    for entry in entries.flatten() {
        let Some(run) = entry.file_name().to_str().and_then(|n| RunId::new(n).ok()) else {
            continue;
        };
        let owner = std::fs::read_to_string(entry.path().join(OWNER_FILE)).ok();
        // An owner line that does not parse is taken as no owner file yet.
        let alive = match owner.as_deref().and_then(parse_owner) {
            Some(owner) => owner_alive(owner),
            None => entry
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_none_or(|age| age < UNCLAIMED_GRACE),
        };
        if !alive && cleanup_run(&run).is_ok() {
            cleaned.push(run);
        }
    }
    cleaned
}

/// When process `pid` started, in clock ticks since boot (field 22 of `/proc/PID/stat`); `None`
/// when there is no such process. Together with the pid it names a process uniquely.
fn process_start_ticks(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name may hold spaces; the fields after it are separated by single spaces.
    let after_name = &stat[stat.rfind(')')? + 2..];
    after_name.split(' ').nth(19)?.parse().ok()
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

/// Takes group and others' access away from the run's shared memory; returns how many files
/// had it. iceoryx2 creates a domain's node-counter segment (`*.global_mgmt`) readable and
/// writable by every user, so that users can share a domain; a run's domain is one user's.
/// Called by the supervisor once its node exists, before any child starts.
pub fn restrict_to_owner(run: &RunId) -> std::io::Result<usize> {
    use std::os::unix::fs::PermissionsExt;
    const OWNER_READ_WRITE: u32 = 0o600;
    const GROUP_AND_OTHERS: u32 = 0o077;
    let prefix = run.prefix();
    let mut changed = 0;
    for entry in std::fs::read_dir(SHM_DIR)?.flatten() {
        if !entry.file_name().to_string_lossy().starts_with(&prefix) {
            continue;
        }
        let mode = entry.metadata()?.permissions().mode();
        if mode & GROUP_AND_OTHERS != 0 {
            std::fs::set_permissions(
                entry.path(),
                std::fs::Permissions::from_mode(OWNER_READ_WRITE),
            )?;
            changed += 1;
        }
    }
    Ok(changed)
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
    fn a_run_of_a_dead_owner_is_swept_and_a_live_one_is_not() {
        let live = RunId::new(&format!("sweep-live-{}", std::process::id())).expect("id");
        let dead = RunId::new(&format!("sweep-dead-{}", std::process::id())).expect("id");
        claim_run(&live).expect("claim");
        std::fs::create_dir_all(dead.root()).expect("dir");
        // A pid that does not exist (beyond pid_max), as a killed supervisor leaves it.
        std::fs::write(dead.root().join(OWNER_FILE), "4294967295 1\n").expect("owner");
        let shm = std::path::Path::new(SHM_DIR).join(format!("{}leftover", dead.prefix()));
        std::fs::write(&shm, b"x").expect("shm file");
        // A claim caught half written (an empty owner file) is a run being set up.
        let half = RunId::new(&format!("sweep-half-{}", std::process::id())).expect("id");
        std::fs::create_dir_all(half.root()).expect("dir");
        std::fs::write(half.root().join(OWNER_FILE), "").expect("owner");
        let cleaned = sweep_stale_runs();
        assert!(cleaned.contains(&dead), "{cleaned:?}");
        assert!(!cleaned.contains(&live));
        assert!(!cleaned.contains(&half) && half.root().exists());
        assert!(run_is_alive(&live) && !run_is_alive(&dead) && !run_is_alive(&half));
        cleanup_run(&half).expect("cleanup");
        assert!(!dead.root().exists() && !shm.exists());
        assert!(live.root().exists());
        cleanup_run(&live).expect("cleanup");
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
