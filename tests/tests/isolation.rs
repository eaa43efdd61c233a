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
