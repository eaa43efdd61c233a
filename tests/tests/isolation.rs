//! A run's shared memory is its user's alone: while a run is going, every file of it in
//! `/dev/shm` has mode 0600 (owner read and write, nothing for group or others; 0200 while
//! iceoryx2 is still setting a new file up, as one created the moment the folder is read) and
//! belongs to the user running it, and nothing in its iceoryx2 folder can be written by anyone else. A
//! supervisor stopped with SIGTERM then removes all of it.

use auv_tests::{effective_uid, leftovers, start_long_run, terminate, Scratch, StartedRun};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

const AUV: &str = env!("CARGO_BIN_EXE_auv");
/// Owner read and write.
const OWNER_ONLY: u32 = 0o600;
/// Owner write only: iceoryx2's mode for a file it has created and not yet initialised.
const BEING_SET_UP: u32 = 0o200;
/// Write permission for group or others.
const WRITABLE_BY_OTHERS: u32 = 0o022;

/// Every path below `dir`, itself included.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut found = vec![dir.to_path_buf()];
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            found.extend(walk(&e.path()));
        }
    }
    found
}

#[test]
fn a_runs_shared_memory_is_owner_only() {
    let scratch = Scratch::new("isolation");
    // Real time, so the run is still going while its files are looked at; every child has
    // joined (so every publisher's data segment exists) once it has started.
    let StartedRun {
        supervisor: mut auv,
        run_id,
        ..
    } = start_long_run(Path::new(AUV), &scratch);
    let me = effective_uid();
    let mut wrong = Vec::new();
    let prefix = format!("auv_{run_id}_");
    let shm: Vec<PathBuf> = std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect();
    for file in &shm {
        let meta = std::fs::metadata(file).expect("metadata");
        let mode = meta.mode() & 0o777;
        if (mode != OWNER_ONLY && mode != BEING_SET_UP) || meta.uid() != me {
            wrong.push(format!(
                "{}: mode {:o}, owner {}",
                file.display(),
                meta.mode() & 0o777,
                meta.uid()
            ));
        }
    }
    let root = auv_runtime::iceoryx_root().join(&run_id);
    let in_root = walk(&root);
    for file in &in_root {
        let meta = std::fs::metadata(file).expect("metadata");
        if meta.mode() & WRITABLE_BY_OTHERS != 0 || meta.uid() != me {
            wrong.push(format!(
                "{}: mode {:o}, owner {}",
                file.display(),
                meta.mode() & 0o777,
                meta.uid()
            ));
        }
    }
    terminate(auv.id());
    let status = auv.wait().expect("auv ends");
    println!(
        "{} files in /dev/shm, {} in the iceoryx2 root; {status}",
        shm.len(),
        in_root.len()
    );
    assert!(!shm.is_empty(), "no shared memory found for run {run_id}");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert_eq!(leftovers(&run_id), Vec::<PathBuf>::new());
}

/// A user the test can switch to: name, uid, gid.
const OTHER_USERS: [(&str, u32, u32); 2] = [("daemon", 1, 1), ("nobody", 65534, 65534)];

/// `program args` run as user `uid`:`gid` with no supplementary groups.
fn as_user(uid: u32, gid: u32, program: &Path) -> std::process::Command {
    let mut command = std::process::Command::new("setpriv");
    command
        .arg(format!("--reuid={uid}"))
        .arg(format!("--regid={gid}"))
        .arg("--clear-groups")
        .arg(program);
    command
}

/// The files of `user`'s run `run_id` in `/dev/shm`.
fn shm_files(run_id: &str) -> Vec<PathBuf> {
    let prefix = format!("auv_{run_id}_");
    std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect()
}

/// Which of `paths` user `uid`:`gid` can open for reading (a folder: list).
fn readable_by(uid: u32, gid: u32, paths: &[PathBuf]) -> Vec<PathBuf> {
    let output = as_user(uid, gid, Path::new("/bin/sh"))
        .arg("-c")
        .arg(r#"for f in "$@"; do if [ -d "$f" ]; then ls "$f" >/dev/null 2>&1 && echo "$f"; else cat "$f" >/dev/null 2>&1 && echo "$f"; fi; done"#)
        .arg("sh")
        .args(paths)
        .output()
        .expect("sh runs");
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(PathBuf::from)
        .collect()
}

/// Two users' runs at once: each user's runs live in a root folder of their own
/// (`/dev/shm/auv-iceoryx2-<uid>`, owner-only), a mission of each completes while both users have a
/// run going, and neither user can read the other's shared memory or list the other's folder.
/// Needs root to switch users (as the test machines run); as another user it checks its own
/// folder only.
#[test]
fn two_users_runs_at_once_both_complete_and_neither_reads_the_others() {
    let scratch = Scratch::new("two-users");
    if effective_uid() != 0 {
        let done = auv_tests::run_auv(
            Path::new(AUV),
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/default.toml"),
            &scratch.path,
        );
        assert_eq!(done.code, Some(0), "{}", done.stderr);
        let root = auv_runtime::iceoryx_root();
        assert!(root.ends_with(format!("auv-iceoryx2-{}", effective_uid())));
        assert_eq!(
            std::fs::metadata(&root).expect("root").mode() & 0o777,
            0o700
        );
        println!("not root: a second user's run was not tried");
        return;
    }
    use std::os::unix::fs::PermissionsExt;
    // A copy of the executable every user can run, whatever the permissions above the build.
    let auv = scratch.path.join("auv");
    std::fs::copy(AUV, &auv).expect("copy auv");
    let default =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/default.toml"))
            .expect("default launch file");
    // What is checked here is the users' separation and a clean stop, not how a starved
    // process is handled (the faults tests do that): these unprivileged real-time runs, beside
    // two missions and whatever else loads the machine, get no real-time priority, so a process
    // that waits a minute for a CPU is not taken for hung.
    let long = std::fs::read_to_string(auv_tests::long_realtime_launch(&scratch)).expect("long")
        + "\n[deadlines]\nmin_hang_s = 60.0\n";
    let mut homes = Vec::new();
    for (name, uid, gid) in OTHER_USERS {
        let home = scratch.path.join(name);
        std::fs::create_dir(&home).expect("home");
        std::os::unix::fs::chown(&home, Some(uid), Some(gid)).expect("chown");
        std::fs::set_permissions(&home, std::fs::Permissions::from_mode(0o700)).expect("chmod");
        std::fs::write(home.join("mission.toml"), &default).expect("mission");
        std::fs::write(home.join("long.toml"), &long).expect("long");
        homes.push(home);
    }
    std::fs::set_permissions(&scratch.path, std::fs::Permissions::from_mode(0o755))
        .expect("chmod scratch");
    // Each user's long run, both going at once.
    let mut long_runs = Vec::new();
    for ((_, uid, gid), home) in OTHER_USERS.iter().zip(&homes) {
        let mut command = as_user(*uid, *gid, &auv);
        command
            .arg("run")
            .arg("long.toml")
            .current_dir(home)
            .env("HOME", home);
        long_runs.push(auv_tests::start_run(command));
    }
    // Neither reads the other's shared memory nor lists the other's run folder.
    let mut wrong = Vec::new();
    for (reader, owner) in [(0, 1), (1, 0)] {
        let (_, uid, gid) = OTHER_USERS[reader];
        let (owner_name, owner_uid, _) = OTHER_USERS[owner];
        let run = &long_runs[owner].run_id;
        let mut theirs = shm_files(run);
        assert!(!theirs.is_empty(), "no shared memory of {owner_name}'s run");
        let root = auv_runtime::iceoryx_root_of(owner_uid);
        let meta = std::fs::symlink_metadata(&root).expect("the owner's root folder");
        assert!(meta.is_dir() && meta.uid() == owner_uid && meta.mode() & 0o777 == 0o700);
        theirs.push(root.clone());
        theirs.push(root.join(run));
        wrong.extend(
            readable_by(uid, gid, &theirs)
                .into_iter()
                .map(|p| format!("{} reads {}", OTHER_USERS[reader].0, p.display())),
        );
    }
    // A mission of each user completes while both long runs go on.
    let missions: Vec<_> = OTHER_USERS
        .iter()
        .zip(&homes)
        .map(|((_, uid, gid), home)| {
            as_user(*uid, *gid, &auv)
                .arg("run")
                .arg("mission.toml")
                .current_dir(home)
                .env("HOME", home)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("mission starts")
        })
        .collect();
    for (mission, (name, _, _)) in missions.into_iter().zip(OTHER_USERS) {
        let out = mission.wait_with_output().expect("mission ends");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{name}'s mission: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for (run, (name, uid, _)) in long_runs.iter_mut().zip(OTHER_USERS) {
        terminate(run.supervisor.id());
        let status = run.supervisor.wait().expect("ends");
        assert_eq!(
            status.code(),
            Some(143),
            "{name}'s long run: {}",
            run.output.text()
        );
        assert_eq!(
            auv_tests::leftovers_of(&run.run_id, uid),
            Vec::<PathBuf>::new(),
            "{name}"
        );
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
