//! Malformed and dangerous launch files: every file in `tests/launch/bad/` is refused by
//! `auv run` before anything starts. Each file says on its second line which key the error must
//! name (`# refused: KEY`) and marks the line it must name with `# <- here` (no mark: line 1,
//! for what is missing from the whole file). The run must exit with code 2, print nothing on
//! standard output (the supervisor announces a run before it starts one), print exactly one
//! line `auv: FILE:LINE: KEY: reason` on standard error (a panic prints more), and leave no
//! process and no iceoryx2 file of any run id of that supervisor (a run claims its iceoryx2
//! folder before its first child starts).

use auv_tests::{files_of_supervisor, processes_of_run, Scratch};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const AUV: &str = env!("CARGO_BIN_EXE_auv");
/// Exit code of a refused launch file (`auv_supervisor::EXIT_USAGE`).
const EXIT_USAGE: i32 = 2;

/// What `auv run` did with one launch file.
struct Refusal {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    files: Vec<PathBuf>,
    processes: Vec<String>,
}

fn run(launch: &Path, cwd: &Path) -> Refusal {
    let child = Command::new(AUV)
        .arg("run")
        .arg(launch)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("auv starts");
    let pid = child.id();
    let output = child.wait_with_output().expect("auv ends");
    Refusal {
        code: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        files: files_of_supervisor(pid),
        processes: processes_of_run(&format!("{pid}-")),
    }
}

/// Runs `launch` and returns what is wrong with the refusal (empty when it is right): the
/// one error line must begin with `prefix`.
fn check(launch: &Path, cwd: &Path, prefix: &str) -> Vec<String> {
    let got = run(launch, cwd);
    let mut wrong = Vec::new();
    if got.code != Some(EXIT_USAGE) {
        wrong.push(format!("exit code {:?}, not {EXIT_USAGE}", got.code));
    }
    if !got.stdout.is_empty() {
        wrong.push(format!("printed on stdout: {:?}", got.stdout));
    }
    let lines: Vec<&str> = got.stderr.lines().collect();
    if lines.len() != 1 || !lines[0].starts_with(prefix) {
        wrong.push(format!(
            "stderr {:?} is not one line `{prefix}...`",
            got.stderr
        ));
    }
    if !got.files.is_empty() {
        wrong.push(format!("iceoryx2 files left: {:?}", got.files));
    }
    if !got.processes.is_empty() {
        wrong.push(format!("processes left: {:?}", got.processes));
    }
    wrong
}

/// The key and line a corpus file expects its error to name.
fn expectation(path: &Path, text: &str) -> (String, usize) {
    let key = text
        .lines()
        .nth(1)
        .and_then(|l| l.strip_prefix("# refused: "))
        .unwrap_or_else(|| panic!("{}: no `# refused: KEY` line", path.display()))
        .trim()
        .to_string();
    let line = text
        .lines()
        .position(|l| l.contains("# <- here"))
        .map_or(1, |i| i + 1);
    (key, line)
}

#[test]
fn every_bad_launch_file_is_refused_with_its_file_line_and_key() {
    let scratch = Scratch::new("bad-launch");
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/launch/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .expect("the corpus folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 25, "only {} bad launch files", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).expect("corpus file reads");
        let (key, line) = expectation(path, &text);
        let prefix = format!("auv: {}:{line}: {key}: ", path.display());
        for wrong in check(path, &scratch.path, &prefix) {
            failures.push(format!("{}: {wrong}", path.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn an_unreadable_launch_file_is_refused_with_its_name() {
    let scratch = Scratch::new("unreadable-launch");
    let missing = scratch.path.join("no-such-file.toml");
    let not_text = scratch.path.join("not-text.toml");
    std::fs::write(&not_text, [0xff, 0xfe, 0x00, b'[', 0x80]).expect("write");
    // A device behind a symlink (read forever), a FIFO nobody writes to (blocks the open), and
    // a valid TOML file of 1 MiB and one byte.
    let zeros = scratch.path.join("zeros.toml");
    std::os::unix::fs::symlink("/dev/zero", &zeros).expect("symlink");
    let fifo = scratch.path.join("fifo.toml");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success(), "mkfifo");
    let huge = scratch.path.join("huge.toml");
    let comment = format!("#{}\n", "x".repeat(1022));
    let mut text = comment.repeat(1024);
    text.push('\n');
    assert_eq!(text.len(), (1 << 20) + 1);
    std::fs::write(&huge, text).expect("write");
    let mut failures = Vec::new();
    for path in [missing, not_text, scratch.path.clone(), zeros, fifo, huge] {
        let prefix = format!("auv: {}: cannot read: ", path.display());
        for wrong in check(&path, &scratch.path, &prefix) {
            failures.push(format!("{}: {wrong}", path.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
