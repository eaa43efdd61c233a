//! The invariants of ARCHITECTURE.md that a reading of the sources can check, checked: a topic's
//! name spelt only in `ipc-types`; the pure libraries' dependency trees free of the runtime,
//! iceoryx2, `anyhow` and `tracing`, and the readers of logs and launch files free of iceoryx2;
//! no `thread::sleep` in the code of a run's processes (every wait watches the stop); no source
//! file over 600 lines outside tests. One `check` helper per invariant, each fed a table.

use ipc_types::{Topic, TopicVisitor};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.rs` file of the workspace (build output aside), relative to the root.
fn sources() -> Vec<PathBuf> {
    fn walk(dir: &Path, root: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name();
            if path.is_dir() {
                if name != "target" && !name.to_string_lossy().starts_with('.') {
                    walk(&path, root, out);
                }
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(
                    path.strip_prefix(root)
                        .expect("below the root")
                        .to_path_buf(),
                );
            }
        }
    }
    let mut out = Vec::new();
    walk(&root(), &root(), &mut out);
    out.sort();
    assert!(out.len() > 100, "only {} sources found", out.len());
    out
}

/// Test code: a `tests` folder (a crate's integration tests, the workspace's multi-process
/// tests), a `tests.rs` module or a module under a `tests` folder; a file's inline test module
/// is left out by [`code_lines`]. Benchmarks' and examples' code is not test code.
fn is_test(path: &Path) -> bool {
    path.starts_with("tests/tests")
        || path.file_name().is_some_and(|n| n == "tests.rs")
        || path
            .components()
            .any(|c| c.as_os_str() == "tests" && !path.starts_with("tests/src"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The lines of a source file before its inline test module (`#[cfg(test)]` then `mod tests {`),
/// numbered from 1.
fn code_lines(path: &Path) -> Vec<(usize, String)> {
    let text = read(path);
    let lines: Vec<&str> = text.lines().collect();
    let end = lines
        .windows(2)
        .position(|w| w[0].trim() == "#[cfg(test)]" && w[1].trim_start().starts_with("mod tests {"))
        .unwrap_or(lines.len());
    (1..)
        .zip(lines[..end].iter().map(|l| l.to_string()))
        .collect()
}

/// Every service name of every topic.
fn topic_names() -> BTreeSet<String> {
    struct Names(BTreeSet<String>);
    impl TopicVisitor for Names {
        type Error = std::convert::Infallible;
        fn visit<T: Topic>(&mut self) -> Result<(), Self::Error> {
            self.0.insert(T::NAME.to_string());
            self.0
                .extend(T::instances().into_iter().map(|(_, name)| name));
            Ok(())
        }
    }
    let mut names = Names(BTreeSet::new());
    let Ok(()) = ipc_types::for_each_topic(&mut names);
    names.0
}

/// The places outside test code where one of `needles` is written, as `path:line`.
fn written(needles: &[String], allowed: impl Fn(&Path) -> bool) -> Vec<String> {
    let mut found = Vec::new();
    for path in sources() {
        if is_test(&path) || allowed(&path) {
            continue;
        }
        for (n, line) in code_lines(&path) {
            if needles.iter().any(|needle| line.contains(needle.as_str())) {
                found.push(format!("{}:{n}: {}", path.display(), line.trim()));
            }
        }
    }
    found
}

#[test]
fn a_topic_name_is_spelt_only_in_ipc_types() {
    let literals: Vec<String> = topic_names()
        .iter()
        .flat_map(|name| [format!("\"{name}\""), format!("\"{name}/")])
        .collect();
    assert!(literals.len() >= 16, "{literals:?}");
    let found = written(&literals, |path| path.starts_with("ipc-types"));
    assert!(
        found.is_empty(),
        "topic names spelt outside ipc-types:\n{}",
        found.join("\n")
    );
}

#[test]
fn no_process_sleeps_through_a_stop() {
    // The code of a run's processes: the runtime, the stage libraries, the logger, the
    // supervisor and the processes' wiring. (The bench's and the soak's own sampling loops are
    // measurements around a run, not part of one.)
    let in_a_run = |path: &Path| path.starts_with("processes") || path.starts_with("src");
    let needles = ["thread::sleep(".to_string()];
    let found = written(&needles, |path| !in_a_run(path));
    assert!(
        found.is_empty(),
        "a wait that does not watch the stop (use the runtime's sleep_until or wait_any):\n{}",
        found.join("\n")
    );
}

/// The packages `package` depends on (normal dependencies, with its own features, as
/// `cargo tree -p` resolves them).
fn dependencies(package: &str) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(root())
        .args([
            "tree",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
            "-p",
            package,
        ])
        .output()
        .expect("cargo tree runs");
    assert!(
        output.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .map(str::to_string)
        .collect()
}

fn check_dependencies(cases: &[(&str, &[&str])]) {
    for (package, forbidden) in cases {
        let deps = dependencies(package);
        assert!(deps.contains(*package), "{package}: {deps:?}");
        let present: Vec<&&str> = forbidden.iter().filter(|f| deps.contains(**f)).collect();
        assert!(present.is_empty(), "{package} depends on {present:?}");
    }
}

#[test]
fn pure_libraries_and_readers_depend_on_no_transport() {
    const STAGE: &[&str] = &["auv-runtime", "iceoryx2", "anyhow", "tracing"];
    const READER: &[&str] = &["auv-runtime", "auv-supervisor", "iceoryx2"];
    check_dependencies(&[
        ("auv-plant", STAGE),
        ("auv-sonar", STAGE),
        ("auv-planner", STAGE),
        ("auv-autopilot", STAGE),
        ("auv-vocabulary", STAGE),
        ("auv-analysis", STAGE),
        ("auv-os", READER),
        ("auv-launch", READER),
        ("auv-console", READER),
        ("auv-logger", READER),
        // A log holds what its numbers were computed with: the report needs no launch file,
        // and so neither the 6-DOF model nor the fuzzy engine behind its configurations.
        (
            "auv-report",
            &[
                "auv-runtime",
                "auv-supervisor",
                "iceoryx2",
                "auv-launch",
                "auv-plant",
                "auv-planner",
                "auv-sonar",
                "auv-autopilot",
            ],
        ),
        // A replay drives one stage through the runtime; the run engine is no part of it.
        ("auv-replay", &["auv-supervisor"]),
    ]);
    // The check itself can fail: the runtime does depend on iceoryx2.
    assert!(dependencies("auv-runtime").contains("iceoryx2"));
}

/// The longest a source file may be, lines, outside tests and data tables.
const MAX_LINES: usize = 600;

#[test]
fn no_source_file_is_over_600_lines() {
    let mut long = Vec::new();
    for path in sources() {
        if is_test(&path) {
            continue;
        }
        let lines = code_lines(&path).len();
        if lines > MAX_LINES {
            long.push(format!("{}: {lines} lines", path.display()));
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
}
