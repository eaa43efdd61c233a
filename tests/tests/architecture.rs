//! The invariants of ARCHITECTURE.md that a reading of the sources can check, checked: a topic's
//! name spelt only in `ipc-types`; the pure libraries' dependency trees free of the runtime,
//! iceoryx2, `anyhow` and `tracing`, and the readers of logs and launch files free of iceoryx2;
//! no `thread::sleep` in the code of a run's processes (every wait watches the stop); no source
//! file over 600 lines outside tests; a run's metrics computed only in `auv-analysis`; no
//! circle among a crate's modules. One `check` helper per invariant, each fed a table.

#[path = "architecture/modules.rs"]
mod modules;
#[path = "architecture/tokens.rs"]
mod tokens;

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
    // What a launch file configures: whoever reads one needs the configuration, not these.
    const COMPUTATION: &[&str] = &[
        "auv-runtime",
        "auv-supervisor",
        "iceoryx2",
        "auv-plant",
        "auv-sonar",
        "auv-planner",
        "auv-autopilot",
    ];
    check_dependencies(&[
        ("auv-plant", STAGE),
        ("auv-sonar", STAGE),
        ("auv-planner", STAGE),
        ("auv-autopilot", STAGE),
        ("auv-vocabulary", STAGE),
        // A stage's configuration is data: reading it needs neither a stage's computation nor
        // the samples' layout.
        (
            "auv-stage-config",
            &[
                "auv-runtime",
                "iceoryx2",
                "anyhow",
                "tracing",
                "nalgebra",
                "ipc-types",
                "auv-plant",
                "auv-sonar",
                "auv-planner",
                "auv-autopilot",
            ],
        ),
        ("auv-analysis", STAGE),
        ("auv-os", READER),
        // The launch file is read and checked through the stages' configuration alone.
        ("auv-launch", COMPUTATION),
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
        // A replay drives one stage's process through the runtime: neither the run engine nor
        // the stage's computation (the 6-DOF model, the estimator, the fuzzy engine, the
        // control loops) is part of it.
        (
            "auv-replay",
            &[
                "auv-supervisor",
                "auv-plant",
                "auv-sonar",
                "auv-planner",
                "auv-autopilot",
            ],
        ),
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

/// The non-test code of `path` (up to its inline test module) as tokens.
fn code_tokens(path: &Path) -> Vec<tokens::Token> {
    let lines: Vec<String> = code_lines(path).into_iter().map(|(_, l)| l).collect();
    tokens::tokens(&lines.join("\n"))
}

/// The names `pub KEYWORD NAME` declares at the top level of the analysis crate's code
/// (`struct`, `fn`).
fn analysis_declares(keyword: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for path in sources() {
        if !path.starts_with("analysis/src") || is_test(&path) {
            continue;
        }
        let t = code_tokens(&path);
        let mut depth = 0usize;
        for (i, token) in t.iter().enumerate() {
            if token.is("{") {
                depth += 1;
            } else if token.is("}") {
                depth = depth.saturating_sub(1);
            } else if depth == 0 && token.is(keyword) && i > 0 && t[i - 1].is("pub") {
                names.extend(t.get(i + 1).and_then(|n| n.ident()).map(str::to_string));
            }
        }
    }
    names
}

/// The struct expressions `Name { .. }` (or `path::Name { .. }`) of a struct in `names` among
/// `t`, as (line, name): a `Name {` that is no declaration (`struct`, `impl`, `for`, `->`,
/// `trait`, `dyn`, generics' `>`), no `let` pattern and no match arm's pattern (`} =>`).
fn struct_literals(t: &[tokens::Token], names: &BTreeSet<String>) -> Vec<(usize, String)> {
    const NOT_AN_EXPRESSION: &[&str] = &[
        "struct", "enum", "union", "impl", "for", "->", "let", "dyn", "trait", "mod", ">",
    ];
    let mut found = Vec::new();
    for i in 0..t.len().saturating_sub(1) {
        let Some(name) = t[i].ident().filter(|n| names.contains(*n)) else {
            continue;
        };
        if !t[i + 1].is("{") {
            continue;
        }
        // Back over the path to the token before it.
        let mut start = i;
        while start >= 2 && t[start - 1].is("::") && t[start - 2].ident().is_some() {
            start -= 2;
        }
        if start > 0 && NOT_AN_EXPRESSION.iter().any(|k| t[start - 1].is(k)) {
            continue;
        }
        let mut depth = 0usize;
        let close = (i + 1..t.len()).find(|&j| {
            if t[j].is("{") {
                depth += 1;
            } else if t[j].is("}") {
                depth -= 1;
            }
            depth == 0
        });
        if close
            .and_then(|j| t.get(j + 1))
            .is_some_and(|after| after.is("=>"))
        {
            continue;
        }
        found.push((t[i].line, name.to_string()));
    }
    found
}

/// The analysis crate's inputs, which the crates that feed it fill in: the run's setup, its
/// deadline budgets and the samples of one cycle.
const ANALYSIS_INPUTS: &[&str] = &["MetricsSetup", "Budgets", "Cycle", "RunSetup"];

/// `text` has struct expressions of `names` at `lines`.
fn check_struct_literals(cases: &[(&str, &[usize])]) {
    let names: BTreeSet<String> = ["Summary", "Clearance"].map(String::from).into();
    for (text, lines) in cases {
        let found: Vec<usize> = struct_literals(&tokens::tokens(text), &names)
            .into_iter()
            .map(|(line, _)| line)
            .collect();
        assert_eq!(found, *lines, "{text}");
    }
}

#[test]
fn struct_expressions_are_told_from_declarations_and_patterns() {
    check_struct_literals(&[
        ("let s = Summary { cycles: 1, ..base };", &[1]),
        (
            "f(auv_analysis::metrics::Clearance {\n obstacle_id: 1 })",
            &[1],
        ),
        ("v.push(\nClearance { a }); Some(Summary {})", &[2, 2]),
        ("pub struct Summary {\n cycles: u64 }", &[]),
        ("impl Summary { fn f() {} }", &[]),
        ("impl std::fmt::Display for Summary {}", &[]),
        ("fn summary(&self) -> Summary {\n Metrics::new() }", &[]),
        ("let Summary { cycles, .. } = s;", &[]),
        ("match c { Clearance { margin_m, .. } => margin_m }", &[]),
        (
            "// Summary { in a comment }\nlet t = \"Summary { in text }\";",
            &[],
        ),
        ("let s: TimingSummary = TimingSummary { x };", &[]),
    ]);
}

/// A metric is computed only in `auv-analysis`; other crates call it and read what it gives.
/// Outside the analysis crate's own code and test code: no struct expression builds one of the
/// structs the analysis crate declares (`pub struct` at the top level of a module), but for its
/// inputs ([`ANALYSIS_INPUTS`]), so a `Summary`, `Clearance` or `TimingSummary` comes only out
/// of `Metrics` or `TimingReport`; and no function is declared under the name of one of its free
/// functions (`clearance_m`, `distance_to_polyline`, ...), the usual sign of a copy. Reading a
/// result's fields is allowed.
#[test]
fn metrics_are_computed_only_in_the_analysis_crate() {
    let results: BTreeSet<String> = analysis_declares("struct")
        .into_iter()
        .filter(|s| !ANALYSIS_INPUTS.contains(&s.as_str()))
        .collect();
    let functions = analysis_declares("fn");
    // The check itself can fail: it sees what the analysis crate declares.
    for expected in [
        "Summary",
        "Clearance",
        "ErrorStats",
        "TimingSummary",
        "Miss",
    ] {
        assert!(results.contains(expected), "{expected} not in {results:?}");
    }
    for expected in ["clearance_m", "distance_to_polyline", "avoiding"] {
        assert!(
            functions.contains(expected),
            "{expected} not in {functions:?}"
        );
    }
    for input in ANALYSIS_INPUTS {
        assert!(
            analysis_declares("struct").contains(*input),
            "{input} is gone"
        );
    }
    let mut found = Vec::new();
    for path in sources() {
        if path.starts_with("analysis") || is_test(&path) {
            continue;
        }
        let t = code_tokens(&path);
        for (line, name) in struct_literals(&t, &results) {
            found.push(format!("{}:{line}: builds a {name}", path.display()));
        }
        for w in t.windows(2) {
            if let Some(name) = w[1]
                .ident()
                .filter(|n| w[0].is("fn") && functions.contains(*n))
            {
                found.push(format!(
                    "{}:{}: declares {name}, which auv-analysis has",
                    path.display(),
                    w[1].line
                ));
            }
        }
    }
    assert!(
        found.is_empty(),
        "metrics computed outside auv-analysis (call it instead):\n{}",
        found.join("\n")
    );
}

/// Every crate of the workspace, each target of each package as `cargo metadata` lists it, with
/// its root file relative to the root: named by its package for a library, else as
/// `package kind name`.
fn crates() -> Vec<(String, PathBuf)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(root())
        .args([
            "metadata",
            "--offline",
            "--no-deps",
            "--format-version",
            "1",
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("cargo metadata gives JSON");
    let mut crates = Vec::new();
    for package in metadata["packages"].as_array().expect("packages") {
        let package_name = package["name"].as_str().expect("a package's name");
        for target in package["targets"].as_array().expect("targets") {
            let kind = target["kind"][0].as_str().expect("a target's kind");
            let name = if kind == "lib" {
                package_name.to_string()
            } else {
                format!(
                    "{package_name} {kind} {}",
                    target["name"].as_str().expect("name")
                )
            };
            let src = Path::new(target["src_path"].as_str().expect("src_path"));
            let src = src.strip_prefix(root()).expect("below the root");
            crates.push((name, src.to_path_buf()));
        }
    }
    assert!(crates.len() > 40, "only {} crates", crates.len());
    crates
}

/// No circle among the modules of a crate: a module depends on another when it names one of
/// its items (see `modules`: through `use`, `crate::`, `super::`, `self::` or a child's name,
/// a re-export followed to the module that declares the item); a child naming its parent counts,
/// a parent declaring `mod child` does not. Every source file must be reached from a crate's
/// root, or the reading missed a `mod`.
#[test]
fn no_circle_among_a_crates_modules() {
    let read = |p: &Path| std::fs::read_to_string(root().join(p)).ok();
    let mut reached = BTreeSet::new();
    let mut found = Vec::new();
    for (name, root_file) in crates() {
        let krate = modules::read_crate(&root_file, &read);
        assert!(
            krate.missing.is_empty(),
            "{name}: no file for {:?}",
            krate.missing
        );
        reached.extend(krate.files().into_iter().map(Path::to_path_buf));
        let graph = krate.dependencies();
        for (component, circle) in modules::cycles(&graph) {
            let steps: Vec<String> = circle
                .windows(2)
                .map(|w| {
                    let e = &graph[&w[0]][&w[1]];
                    format!(
                        "  {} -> {}: {}:{} `{}`",
                        w[0],
                        w[1],
                        e.file.display(),
                        e.line,
                        e.path
                    )
                })
                .collect();
            found.push(format!(
                "{name}: {} (component {component:?})\n{}",
                circle.join(" -> "),
                steps.join("\n")
            ));
        }
    }
    let unreached: Vec<String> = sources()
        .into_iter()
        .filter(|p| !reached.contains(p))
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        unreached.is_empty(),
        "not reached from any crate's root: {unreached:?}"
    );
    assert!(
        found.is_empty(),
        "circles among modules:\n{}",
        found.join("\n")
    );
}
