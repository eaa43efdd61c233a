//! Gives every executable of this package the identity of the sources it was built from,
//! `AUV_BUILD_ID`: a hash of the source files of every crate that goes into an executable, the
//! lock file and the build profile. `auv run` starts the per-process executables beside it only
//! when they carry its own identity, so an executable left over from other sources is never
//! started by mistake.

use std::path::{Path, PathBuf};

/// The folders and files whose contents make up a build; `tests` holds no executable's code.
const SOURCES: &[&str] = &[
    "Cargo.toml",
    "Cargo.lock",
    "build.rs",
    "src",
    "vocabulary",
    "console",
    "analysis",
    "launch-file",
    "ipc-types",
    "processes",
    "bench",
    "replay",
    "report",
    "campaign",
];

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let mut files = Vec::new();
    for source in SOURCES {
        let path = root.join(source);
        println!("cargo:rerun-if-changed={}", path.display());
        collect(&path, &mut files);
    }
    files.sort();
    // FNV-1a over each file's relative path and contents: stable across toolchains, which only
    // matters in that the same sources give the same identity.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in bytes {
            hash ^= u64::from(*b);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for file in &files {
        let relative = file.strip_prefix(&root).unwrap_or(file);
        feed(relative.to_string_lossy().as_bytes());
        feed(&[0]);
        feed(&std::fs::read(file).unwrap_or_default());
        feed(&[0]);
    }
    for key in ["PROFILE", "TARGET", "OPT_LEVEL", "DEBUG"] {
        feed(std::env::var(key).unwrap_or_default().as_bytes());
        feed(&[0]);
    }
    println!("cargo:rustc-env=AUV_BUILD_ID={hash:016x}");
}

/// Every file under `path` (itself, if a file), skipping build output.
fn collect(path: &Path, files: &mut Vec<PathBuf>) {
    if path.is_file() {
        files.push(path.to_path_buf());
        return;
    }
    let Ok(entries) = std::fs::read_dir(path) else {
        return;
    };
    for entry in entries.flatten() {
        let p = entry.path();
        if p.file_name().is_some_and(|n| n == "target") {
            continue;
        }
        collect(&p, files);
    }
}
