//! Recovery of a log whose writer was killed: every message of the complete records before the
//! damage, rewritten into a properly finished, indexed file.

use crate::{LogError, SinkOptions};
use mcap::read::{LinearReader, MessageStream, Options};
use std::io::BufWriter;
use std::path::Path;

/// What [`recover`] saved.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Recovered {
    pub messages: u64,
    pub channels: usize,
    pub metadata: usize,
    /// Whether the input was already a finished file.
    pub was_finished: bool,
    /// Log time of the first message saved, ns (0 when none was).
    pub first_log_time_ns: u64,
    /// Log time of the last message saved, ns.
    pub last_log_time_ns: u64,
}

impl Recovered {
    /// How much log time the saved messages span, s.
    pub fn span_s(&self) -> f64 {
        self.last_log_time_ns.saturating_sub(self.first_log_time_ns) as f64 / 1e9
    }
}

/// Reads `input` (a finished log, or one cut short by a crash) from the start and writes every
/// message and metadata record that survived into `output`, finished and indexed, with the
/// chunking and compression of `options`. Records after the first damaged one are lost: with
/// the logger closing a chunk every second, that is at most about the last second. A file that
/// does not start with the MCAP magic is refused, and so is an `output` that exists: recovery
/// never writes over anything.
pub fn recover(input: &Path, output: &Path, options: &SinkOptions) -> Result<Recovered, LogError> {
    let bytes = std::fs::read(input).map_err(|source| LogError::Read {
        path: input.to_path_buf(),
        source,
    })?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(LogError::NotMcap {
            path: input.to_path_buf(),
        });
    }
    let mut report = Recovered {
        was_finished: mcap::read::footer(&bytes).is_ok() && bytes.ends_with(mcap::MAGIC),
        ..Recovered::default()
    };
    // Never over another file: an existing output is refused.
    let file = std::fs::File::create_new(output).map_err(|source| LogError::Create {
        path: output.to_path_buf(),
        source,
    })?;
    let mut writer = options.to_write_options().create(BufWriter::new(file))?;
    let mut channels = std::collections::BTreeSet::new();
    let stream = MessageStream::new_with_options(&bytes, Options::IgnoreEndMagic.into())?;
    for message in stream {
        // The first damaged record ends what can be trusted.
        let Ok(message) = message else { break };
        channels.insert(message.channel.id);
        if report.messages == 0 || message.log_time < report.first_log_time_ns {
            report.first_log_time_ns = message.log_time;
        }
        report.last_log_time_ns = report.last_log_time_ns.max(message.log_time);
        writer.write(&message)?;
        report.messages += 1;
    }
    if let Ok(records) = LinearReader::new_with_options(&bytes, Options::IgnoreEndMagic.into()) {
        for record in records {
            match record {
                Ok(mcap::records::Record::Metadata(metadata)) => {
                    writer.write_metadata(&metadata)?;
                    report.metadata += 1;
                }
                Ok(_) => {}
                Err(_) => break,
            }
        }
    }
    writer.finish()?;
    report.channels = channels.len();
    Ok(report)
}

/// True when `path` is an MCAP file that was never finished (it starts with the MCAP magic
/// and does not end with it: its writer was stopped or killed), the files [`recover`] is for.
pub fn is_unfinished(path: &Path) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    let magic = mcap::MAGIC;
    let Ok(mut file) = std::fs::File::open(path) else {
        return false;
    };
    let mut head = vec![0; magic.len()];
    if file.read_exact(&mut head).is_err() || head != magic {
        return false;
    }
    let mut tail = vec![0; magic.len()];
    let at_end = file
        .seek(SeekFrom::End(-(magic.len() as i64)))
        .and_then(|_| file.read_exact(&mut tail));
    at_end.is_err()
        || tail != magic
        || file
            .metadata()
            .is_ok_and(|m| m.len() < 2 * magic.len() as u64)
}

/// Recovers `path` in place: into a temporary file beside it, then renamed over it.
pub fn recover_in_place(path: &Path, options: &SinkOptions) -> Result<Recovered, LogError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".recovering");
    let tmp = std::path::PathBuf::from(tmp);
    // A temporary file left by a recovery that was itself killed is ours to replace.
    match std::fs::remove_file(&tmp) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(LogError::Io(e)),
        _ => {}
    }
    // On any failure (a full disk) the temporary file goes: the original stays as it was.
    let done = recover(path, &tmp, options).and_then(|report| {
        std::fs::rename(&tmp, path)
            .map_err(LogError::Io)
            .map(|()| report)
    });
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{read_messages, McapSink};

    #[derive(serde::Serialize, schemars::JsonSchema)]
    struct Sample {
        k: u64,
        x: f64,
    }

    /// Writes `flushed` messages and flushes, then `unflushed` more, and abandons the writer as
    /// a kill would; cuts `cut` bytes off the end; recovers and compares the count.
    fn check(flushed: u64, unflushed: u64, cut: usize, expected: u64) {
        let dir = std::env::temp_dir().join(format!(
            "auv-recover-{}-{flushed}-{unflushed}-{cut}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("killed.mcap");
        let mut sink = McapSink::create(&path, SinkOptions::default()).expect("sink");
        let ch = sink.add_json_topic_for::<Sample>("t").expect("topic");
        let mut meta = std::collections::BTreeMap::new();
        meta.insert(
            auv_vocabulary::log_metadata::RUN_ID.to_string(),
            "r".to_string(),
        );
        sink.add_metadata(auv_vocabulary::log_metadata::RUN, meta)
            .expect("metadata");
        for k in 0..flushed + unflushed {
            sink.write_json(
                ch,
                k as u32,
                k,
                k,
                &Sample {
                    k,
                    x: k as f64 / 3.0,
                },
            )
            .expect("write");
            if k + 1 == flushed {
                sink.flush().expect("flush");
            }
        }
        // A killed process finishes nothing.
        std::mem::forget(sink);
        let bytes = std::fs::read(&path).expect("read");
        std::fs::write(&path, &bytes[..bytes.len().saturating_sub(cut)]).expect("cut");
        assert!(
            read_messages(&path).is_err(),
            "an unfinished file is not readable as it is"
        );
        let out = dir.join("recovered.mcap");
        let report = recover(&path, &out, &SinkOptions::default()).expect("recover");
        assert_eq!(report.messages, expected);
        assert!(!report.was_finished);
        assert_eq!(report.metadata, 1);
        let messages = read_messages(&out).expect("the recovered file reads");
        assert_eq!(messages.len() as u64, expected);
        assert!(messages
            .iter()
            .enumerate()
            .all(|(i, m)| m.json["k"] == i as u64));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn what_is_not_mcap_is_refused_and_left_alone() {
        let dir = std::env::temp_dir().join(format!("auv-recover-refused-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("folder");
        for (name, bytes) in [
            ("notes.txt", &b"# Notes\nnot a log\n"[..]),
            ("empty.mcap", &b""[..]),
            ("short.mcap", &mcap::MAGIC[..4]),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, bytes).expect("write");
            let in_place = recover_in_place(&path, &SinkOptions::default());
            assert!(
                matches!(in_place, Err(LogError::NotMcap { .. })),
                "{name}: {in_place:?}"
            );
            assert_eq!(
                std::fs::read(&path).expect("read"),
                bytes,
                "{name}: untouched"
            );
            let out = dir.join(format!("{name}.out"));
            assert!(recover(&path, &out, &SinkOptions::default()).is_err());
            assert!(!out.exists(), "{name}: nothing written");
        }
        // An existing output is refused and kept.
        let log = dir.join("log.mcap");
        let sink = McapSink::create(&log, SinkOptions::default()).expect("sink");
        sink.finish().expect("finish");
        let other = dir.join("other.txt");
        std::fs::write(&other, "keep me").expect("write");
        let refused = recover(&log, &other, &SinkOptions::default());
        assert!(
            matches!(refused, Err(LogError::Create { .. })),
            "{refused:?}"
        );
        assert_eq!(std::fs::read_to_string(&other).expect("read"), "keep me");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn unfinished_files_are_told_apart() {
        let dir = std::env::temp_dir().join(format!("auv-unfinished-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("folder");
        let finished = dir.join("finished.mcap");
        McapSink::create(&finished, SinkOptions::default())
            .expect("sink")
            .finish()
            .expect("finish");
        let bytes = std::fs::read(&finished).expect("read");
        let cut = dir.join("cut.mcap");
        std::fs::write(&cut, &bytes[..bytes.len() - 1]).expect("write");
        let text = dir.join("notes.txt");
        std::fs::write(&text, "notes").expect("write");
        for (path, unfinished) in [
            (&finished, false),
            (&cut, true),
            (&text, false),
            (&dir.join("absent.mcap"), false),
        ] {
            assert_eq!(is_unfinished(path), unfinished, "{}", path.display());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_killed_log_keeps_what_was_flushed() {
        check(150, 10, 0, 150);
        check(150, 10, 3, 150);
        check(0, 0, 0, 0);
    }
}
