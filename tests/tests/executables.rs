//! Which executables a run's processes are. `auv run` hands the run to `auv-supervisor` and the
//! executable of each process when all of them sit beside it and are of its build; otherwise,
//! or with `--one-executable`, `auv` plays every role. `auv-supervisor` refuses a process
//! executable of another build.

use auv_tests::{long_realtime_launch, start_run, terminate, wait_gone, Scratch};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// The executables of a build, by file name.
const EXECUTABLES: &[&str] = &[
    "auv",
    "auv-supervisor",
    "auv-plant",
    "auv-sonar",
    "auv-planner",
    "auv-autopilot",
    "auv-logger",
];

/// Starts `program ARGS LAUNCH`, waits until every child has joined and returns the executable
/// of the supervisor and of each child (`/proc/PID/exe`) with each child's command line; then
/// stops the run.
fn executables_of_run(program: &Path, args: &[&str], launch: &Path) -> Vec<(PathBuf, String)> {
    let mut command = Command::new(program);
    command.args(args).arg(launch);
    let mut run = start_run(command);
    let found: Vec<(PathBuf, String)> = std::iter::once(run.supervisor.id())
        .chain(run.pids.iter().copied())
        .map(|pid| {
            let exe = std::fs::read_link(format!("/proc/{pid}/exe")).expect("a live process");
            let cmdline = std::fs::read(format!("/proc/{pid}/cmdline"))
                .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
                .unwrap_or_default();
            (exe, cmdline)
        })
        .collect();
    terminate(run.supervisor.id());
    run.supervisor.wait().expect("the run ends");
    found
}

/// `name` of the build under test in `dir`: a hard link (a copy where links are refused).
fn place(name: &str, dir: &Path) {
    let from = Path::new(AUV).with_file_name(name);
    let to = dir.join(name);
    if std::fs::hard_link(&from, &to).is_err() {
        std::fs::copy(&from, &to).expect("copy an executable");
    }
}

fn check(dir: &Path, args: &[&str], launch: &Path, per_process: bool) {
    let found = executables_of_run(&dir.join("auv"), args, launch);
    assert_eq!(found.len(), 6, "{found:?}");
    for (i, (exe, cmdline)) in found.iter().enumerate() {
        assert_eq!(exe.parent(), Some(dir), "{exe:?} of {found:?}");
        let name = exe.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if per_process {
            let want = if i == 0 { "auv-supervisor" } else { "auv-" };
            assert!(name.starts_with(want), "{args:?}: {found:?}");
            assert!(!cmdline.contains(" child "), "{args:?}: {found:?}");
        } else {
            assert_eq!(name, "auv", "{args:?}: {found:?}");
            assert_eq!(i > 0, cmdline.contains(" child "), "{args:?}: {found:?}");
        }
    }
}

#[test]
fn auv_run_hands_over_to_the_executables_of_its_own_build_only() {
    let scratch = Scratch::new("executables");
    let launch = long_realtime_launch(&scratch);
    let build = Path::new(AUV).parent().expect("the build's folder");
    // Every executable of the build beside `auv`: each process is its own executable.
    check(build, &["run"], &launch, true);
    // Unless told otherwise.
    check(build, &["run", "--one-executable"], &launch, false);
    // `auv` alone: it plays every role.
    let alone = scratch.path.join("alone");
    std::fs::create_dir_all(&alone).expect("folder");
    place("auv", &alone);
    check(&alone, &["run"], &launch, false);
    // One of them not of this build (here not even an executable of ours): `auv` plays every
    // role, and `auv-supervisor` refuses to start it.
    let mixed = scratch.path.join("mixed");
    std::fs::create_dir_all(&mixed).expect("folder");
    for name in EXECUTABLES.iter().filter(|n| **n != "auv-logger") {
        place(name, &mixed);
    }
    let stand_in = mixed.join("auv-logger");
    std::fs::write(
        &stand_in,
        format!(
            "#!/bin/sh\nexec {} \"$@\"\n",
            build.join("auv-logger").display()
        ),
    )
    .expect("stand-in");
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&stand_in, std::fs::Permissions::from_mode(0o755))
            .expect("executable");
    }
    check(&mixed, &["run"], &launch, false);
    let refused = Command::new(mixed.join("auv-supervisor"))
        .arg(&launch)
        .current_dir(&scratch.path)
        .output()
        .expect("auv-supervisor runs");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("auv-logger is not of this supervisor's build"),
        "{stderr}"
    );
    for pid in std::fs::read_dir("/proc")
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
    {
        let exe = std::fs::read_link(format!("/proc/{pid}/exe")).unwrap_or_default();
        if exe.starts_with(&scratch.path) {
            assert!(
                wait_gone(pid, Duration::from_secs(5)),
                "{exe:?} outlived its run"
            );
        }
    }
}
