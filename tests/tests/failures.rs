//! Runs that cannot go to their end: a missing executable, a child that dies before or as the
//! run starts. Each ends with one clear cause and leaves no process and no
//! iceoryx2 file behind.

use auv_launch::LaunchFile;
use auv_runtime::RunId;
use auv_supervisor::{run, Programs, RunError, RunOptions};
use auv_tests::{leftovers, Scratch};
use std::path::{Path, PathBuf};

const AUV: &str = env!("CARGO_BIN_EXE_auv");

fn launch(scratch: &Scratch) -> (LaunchFile, PathBuf, String) {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/default.toml"))
            .expect("default launch file")
            .replace("dir = \"logs\"", "")
            + &format!(
                "\n[logger]\ndir = \"{}\"\n",
                scratch.path.join("logs").display()
            );
    let path = scratch.write("launch.toml", &text);
    let launch = LaunchFile::parse(&path, &text).expect("valid");
    (launch, path, text)
}

/// Processes whose command line names `run_id`.
fn processes_of(run_id: &RunId) -> Vec<String> {
    let needle = format!("--run-id\0{}\0", run_id.as_str());
    std::fs::read_dir("/proc")
        .expect("/proc")
        .flatten()
        .filter_map(|e| std::fs::read(e.path().join("cmdline")).ok())
        .filter(|c| String::from_utf8_lossy(c).contains(&needle))
        .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
        .collect()
}

/// Runs the default launch file with `programs` and checks that it fails as `expected` says,
/// leaving nothing behind.
fn check(
    name: &str,
    programs: impl Fn(&Scratch) -> Programs,
    expected: impl Fn(&RunError) -> bool,
) {
    let scratch = Scratch::new(name);
    let (launch, path, text) = launch(&scratch);
    let run_id = RunId::new(&format!("test-{name}-{}", std::process::id())).expect("run id");
    let mut options = RunOptions::new(programs(&scratch));
    options.run_id = Some(run_id.clone());
    let result = run(&launch, &path, &text, &options);
    match result {
        Err(e) => {
            assert!(expected(&e), "{name}: unexpected error: {e}");
            assert!(!e.to_string().contains('\n'), "{name}: not one line: {e}");
        }
        Ok(outcome) => panic!("{name}: the run succeeded: {:?}", outcome.end),
    }
    assert_eq!(
        processes_of(&run_id),
        Vec::<String>::new(),
        "{name}: processes left"
    );
    assert_eq!(
        leftovers(run_id.as_str()),
        Vec::<PathBuf>::new(),
        "{name}: files left"
    );
}

/// A stand-in for `auv` that makes one process fail in a given way and runs the others.
fn wrapper(scratch: &Scratch, process: &str, failure: &str) -> Programs {
    let script = scratch.write(
        "auv-wrapper",
        &format!("#!/bin/sh\nif [ \"$2\" = {process} ]; then {failure}; fi\nexec {AUV} \"$@\"\n"),
    );
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    Programs::MultiCall(script)
}

#[test]
fn a_missing_executable_is_named_and_nothing_starts() {
    check(
        "missing",
        |s| Programs::Directory(s.path.join("no-such-dir")),
        |e| matches!(e, RunError::MissingBinary(p) if p.ends_with("auv-logger")),
    );
}

#[test]
fn a_child_that_exits_early_ends_the_run_with_its_cause() {
    check(
        "early-exit",
        |s| wrapper(s, "sonar", "echo 'auv-sonar: injected failure' >&2; exit 7"),
        |e| {
            let text = e.to_string();
            text.contains("sonar")
                && text.contains("exit code 7")
                && text.contains("injected failure")
        },
    );
}

/// A tmpfs of `size` mounted at `dir` for as long as it lives.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> Option<SmallDisk> {
        std::fs::create_dir_all(dir).expect("mount point");
        let ok = std::process::Command::new("mount")
            .args([
                "-t",
                "tmpfs",
                "-o",
                &format!("size={size},mode=0755"),
                "tmpfs",
            ])
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| SmallDisk(dir.to_path_buf()))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

/// A full disk under the log: the logger's failure to write is a logger fault like a kill.
/// It is restarted (each new logger fails again, before or as it starts its file), and past
/// its restarts the run goes on without a log, by default. The mission ends as it would (the
/// logger is off the control path: the fins are never left without a command), the exit code
/// is 7 and says why, and nothing is left but what the logger managed to write: no empty log,
/// no `.recovering` file, no empty summary, no iceoryx2 file.
#[test]
fn a_full_disk_under_the_log_ends_the_run_with_7_and_leaves_no_debris() {
    let scratch = Scratch::new("disk-full");
    let logs = scratch.path.join("logs");
    // 1 MiB: the default mission's log is about 6 MB.
    let Some(disk) = SmallDisk::mount(&logs, "1m") else {
        assert_ne!(
            auv_tests::effective_uid(),
            0,
            "root could not mount a tmpfs at {}",
            logs.display()
        );
        println!("not root: no small disk to fill, nothing tried");
        return;
    };
    let (_, path, _) = launch(&scratch);
    let done = auv_tests::run_auv(Path::new(AUV), &path, &scratch.path);
    let files: Vec<(String, u64)> = std::fs::read_dir(&logs)
        .expect("logs")
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                e.metadata().map(|m| m.len()).unwrap_or(0),
            )
        })
        .collect();
    drop(disk);
    let all = format!("{}\n{}", done.stdout, done.stderr);
    assert_eq!(done.code, Some(7), "{all}");
    for expected in [
        "No space left on device",
        "logger used up its 3 restarts: the run goes on without it",
        "the log is incomplete",
        "auv: mission complete",
    ] {
        assert!(all.contains(expected), "no `{expected}` in:\n{all}");
    }
    // The first log, cut short where the disk filled, and nothing else.
    assert_eq!(files.len(), 1, "{files:?}");
    assert!(files[0].0.ends_with(".mcap") && files[0].1 > 0, "{files:?}");
    let run_id = done.run_id.expect("run id");
    assert_eq!(leftovers(&run_id), Vec::<PathBuf>::new());
}
