//! Checks logs written by `McapSink` with the independent Python reader
//! (`tests/python/check_mcap.py`, PyPI package `mcap`).
//!
//! Without the Python package this prints a note and passes, unless `AUV_REQUIRE_PYTHON_MCAP=1`
//! is set (as in CI), in which case it fails.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use auv_logger::{json_schema_of, Compression, McapSink, SinkOptions};

#[derive(serde::Serialize, schemars::JsonSchema)]
struct Beam {
    range_m: f64,
    intensity: u32,
}

#[derive(serde::Serialize, schemars::JsonSchema)]
struct Scan {
    stamp_ns: u64,
    heading_rad: f64,
    beams: Vec<Beam>,
    blocked: Vec<Vec<u32>>,
}

#[derive(serde::Serialize, schemars::JsonSchema)]
struct Depth {
    depth_m: f64,
}

const TOPICS: [&str; 3] = ["/nav/depth", "/sonar/scan", "/vehicle/heartbeat"];

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/python/check_mcap.py")
}

/// Whether `python3` can import `mcap`; fails the test if it cannot and CI requires it.
fn python_mcap_available() -> bool {
    let probe = Command::new("python3").args(["-c", "import mcap"]).output();
    let problem = match &probe {
        Ok(out) if out.status.success() => return true,
        Ok(out) => {
            // The last line of the traceback: "ModuleNotFoundError: No module named 'mcap'".
            let stderr = String::from_utf8_lossy(&out.stderr);
            let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
            last.unwrap_or("python3 failed without output")
                .trim()
                .to_owned()
        }
        Err(err) => format!("cannot run python3: {err}"),
    };
    let required = std::env::var("AUV_REQUIRE_PYTHON_MCAP").is_ok_and(|v| v == "1");
    assert!(
        !required,
        "AUV_REQUIRE_PYTHON_MCAP=1 but `python3 -c \"import mcap\"` failed \
         (install it with `pip install mcap`): {problem}"
    );
    eprintln!(
        "note: skipping the Python MCAP check, `python3 -c \"import mcap\"` failed: {problem} \
         (pip install mcap; set AUV_REQUIRE_PYTHON_MCAP=1 to make this a failure)"
    );
    false
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("auv-logger-python")
        .join(format!("{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Writes a log with three topics (`n` messages on each of the first two, `n / 10` on the
/// heartbeat), metadata and an attachment; returns the total message count.
fn write_log(path: &Path, compression: Compression, n: u32) -> u64 {
    let options = SinkOptions {
        compression,
        chunk_size_bytes: 8 * 1024,
        ..SinkOptions::default()
    };
    let mut sink = McapSink::create(path, options).expect("create the log");
    let depth = sink
        .add_json_topic(TOPICS[0], "auv.Depth", &json_schema_of::<Depth>())
        .unwrap();
    let scan = sink.add_json_topic_for::<Scan>(TOPICS[1]).unwrap();
    let heartbeat = sink
        .add_json_topic(
            TOPICS[2],
            "auv.Heartbeat",
            &serde_json::json!({"type": "object", "properties": {"alive": {"type": "boolean"}}}),
        )
        .unwrap();
    sink.add_metadata(
        "run",
        BTreeMap::from([
            ("run_id".to_owned(), "python-check".to_owned()),
            ("clock_mode".to_owned(), "simulated".to_owned()),
        ]),
    )
    .unwrap();
    sink.add_attachment("launch.toml", "application/toml", 0, 0, b"[logger]\n")
        .unwrap();
    let mut total = 0;
    for seq in 0..n {
        let t = 1_000_000_000 + u64::from(seq) * 10_000_000;
        let d = Depth {
            depth_m: f64::from(seq) * 0.1 - 1.0 / 3.0,
        };
        sink.write_json(depth, seq, t, t, &d).unwrap();
        let s = Scan {
            stamp_ns: u64::MAX - u64::from(seq),
            heading_rad: f64::from(seq).sin(),
            beams: (0..seq % 7)
                .map(|i| Beam {
                    range_m: f64::from(i) * 1.5e-3,
                    intensity: u32::MAX - i,
                })
                .collect(),
            blocked: vec![vec![seq; (seq % 3) as usize]; (seq % 4) as usize],
        };
        sink.write_json(scan, seq, t + 1, t, &s).unwrap();
        total += 2;
        if seq % 10 == 0 {
            sink.write_json(
                heartbeat,
                seq / 10,
                t + 2,
                t,
                &serde_json::json!({"alive": true}),
            )
            .unwrap();
            total += 1;
        }
    }
    let summary = sink.finish().expect("finish the log");
    assert_eq!(summary.message_count, total);
    total
}

fn run_script(args: &[&std::ffi::OsStr]) -> Output {
    Command::new("python3")
        .arg(script())
        .args(args)
        .output()
        .expect("run check_mcap.py")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn python_reader_accepts_our_logs() {
    if !python_mcap_available() {
        return;
    }
    let dir = scratch_dir("accept");
    let mut files = Vec::new();
    let mut expected = String::new();
    for (name, compression) in [
        ("zstd", Compression::Zstd),
        ("lz4", Compression::Lz4),
        ("none", Compression::None),
    ] {
        let path = dir.join(format!("{name}.mcap"));
        let total = write_log(&path, compression, 300);
        expected.push_str(&format!(
            "{}: {total} messages on 3 channels, topics: {}\n",
            path.display(),
            TOPICS.join(", ")
        ));
        files.push(path);
    }
    let mut args: Vec<&std::ffi::OsStr> = Vec::new();
    for topic in TOPICS {
        args.push("--expect-topic".as_ref());
        args.push(topic.as_ref());
    }
    args.extend(files.iter().map(|p| p.as_os_str()));
    let out = run_script(&args);
    assert!(
        out.status.success(),
        "check_mcap.py failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
    assert_eq!(text(&out.stdout), expected);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn python_reader_rejects_bad_logs() {
    if !python_mcap_available() {
        return;
    }
    let dir = scratch_dir("reject");

    // A required topic that is not in the log.
    let good = dir.join("good.mcap");
    write_log(&good, Compression::Zstd, 20);
    let out = run_script(&[
        "--expect-topic".as_ref(),
        "/missing".as_ref(),
        good.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("expected topic '/missing' has no channel"),
        "{}",
        text(&out.stderr)
    );

    // A flipped byte inside an uncompressed chunk: the chunk CRC no longer matches.
    let corrupt = dir.join("corrupt.mcap");
    write_log(&corrupt, Compression::None, 50);
    let mut bytes = std::fs::read(&corrupt).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunk = summary.chunk_indexes.last().unwrap();
    let middle = (chunk.chunk_start_offset + chunk.chunk_length - 16) as usize;
    bytes[middle] ^= 0x20;
    std::fs::write(&corrupt, &bytes).unwrap();

    // An unfinished log (cut short): no summary, no footer.
    let truncated = dir.join("truncated.mcap");
    write_log(&truncated, Compression::Zstd, 50);
    let bytes = std::fs::read(&truncated).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() * 2 / 3]).unwrap();

    let out = run_script(&[good.as_os_str(), corrupt.as_os_str(), truncated.as_os_str()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(text(&out.stdout).starts_with(&format!("{}: ", good.display())));
    assert!(
        stderr.contains(&format!("{}: FAILED: ", corrupt.display()))
            && stderr.to_lowercase().contains("crc"),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("{}: FAILED: ", truncated.display())),
        "{stderr}"
    );
    assert!(stderr.contains("2 of 3 files failed"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
