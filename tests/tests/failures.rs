//! Runs that cannot go to their end: a missing executable, a child that dies before or as the
//! run starts. Each ends with one clear cause and leaves no process and no
//! iceoryx2 file behind.

use auv_runtime::RunId;
use auv_supervisor::{run, LaunchFile, Programs, RunError, RunOptions};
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
