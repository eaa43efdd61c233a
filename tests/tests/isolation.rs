//! A run's shared memory is its user's alone: while a run is going, every file of it in
//! `/dev/shm` has mode 0600 (owner read and write, nothing for group or others) and belongs to
//! the user running it, and nothing in its iceoryx2 folder can be written by anyone else. A
//! supervisor stopped with SIGTERM then removes all of it.

use auv_tests::{effective_uid, leftovers, terminate, Scratch};
use std::io::{BufRead, BufReader};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const AUV: &str = env!("CARGO_BIN_EXE_auv");
/// Owner read and write.
const OWNER_ONLY: u32 = 0o600;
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
    // Real time, so the run is still going while its files are looked at.
    let long =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/default.toml"))
            .expect("default launch file")
            .replace("clock = \"lockstep\"", "clock = \"realtime\"");
    let launch = scratch.write("long.toml", &long);
    let mut auv = Command::new(AUV)
        .arg("run")
        .arg(&launch)
        .current_dir(&scratch.path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("auv starts");
    let stdout = auv.stdout.take().expect("stdout");
    // Every child has joined (so every publisher's data segment exists) once this is said.
    let started = BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .find(|l| l.contains(" started: "))
        .expect("a start line");
    let run_id = started
        .split_whitespace()
        .nth(2)
        .expect("run id")
        .to_string();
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
        if meta.mode() & 0o777 != OWNER_ONLY || meta.uid() != me {
            wrong.push(format!(
                "{}: mode {:o}, owner {}",
                file.display(),
                meta.mode() & 0o777,
                meta.uid()
            ));
        }
    }
    let root = Path::new("/tmp/iceoryx2/auv").join(&run_id);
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
