//! Round-trip tests: everything goes through the data-driven [`check`] helper, plus a few
//! targeted tests of the error paths.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Cursor;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::*;

#[derive(Serialize, Deserialize, schemars::JsonSchema, Clone, Debug, PartialEq)]
struct Ping {
    range_m: f64,
    bearing_rad: f64,
    intensity: u32,
}

#[derive(Serialize, Deserialize, schemars::JsonSchema, Clone, Debug, PartialEq)]
struct Sample {
    seq: u32,
    stamp_ns: u64,
    depth_m: f64,
    position_m: [f64; 3],
    pings: Vec<Ping>,
    grid: Vec<Vec<u32>>,
    label: String,
}

#[derive(Serialize, Deserialize, schemars::JsonSchema, Clone, Debug, PartialEq)]
struct Status {
    mode: String,
    battery_v: f64,
    faults: Vec<u64>,
}

const SAMPLE_FIELDS: &[&str] = &[
    "seq",
    "stamp_ns",
    "depth_m",
    "position_m",
    "pings",
    "grid",
    "label",
];
const STATUS_FIELDS: &[&str] = &["mode", "battery_v", "faults"];

/// A deterministic xorshift generator, so the data covers odd floats without a rand crate.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// Any finite f64, including extremes, subnormals and -0.0.
    fn f64(&mut self) -> f64 {
        const SPECIAL: [f64; 6] = [-0.0, 0.0, f64::MAX, f64::MIN, f64::MIN_POSITIVE, 5e-324];
        let r = self.next();
        if r.is_multiple_of(17) {
            return SPECIAL[(r / 17 % SPECIAL.len() as u64) as usize];
        }
        loop {
            let f = f64::from_bits(self.next());
            if f.is_finite() {
                return f;
            }
        }
    }

    fn u64(&mut self) -> u64 {
        match self.next() % 5 {
            0 => u64::MAX,
            1 => 0,
            _ => self.next(),
        }
    }

    fn u32(&mut self) -> u32 {
        (self.u64() >> 32) as u32
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Sample,
    Status,
}

#[derive(Clone, Debug, PartialEq)]
enum Value {
    Sample(Sample),
    Status(Status),
}

impl Value {
    fn json(&self) -> serde_json::Value {
        let v = match self {
            Value::Sample(s) => serde_json::to_value(s),
            Value::Status(s) => serde_json::to_value(s),
        };
        v.expect("test values serialize")
    }

    fn make(kind: Kind, seq: u32, rng: &mut Rng) -> Self {
        match kind {
            Kind::Sample => Value::Sample(Sample {
                seq,
                stamp_ns: rng.u64(),
                depth_m: rng.f64(),
                position_m: [rng.f64(), rng.f64(), rng.f64()],
                pings: (0..rng.next() % 6)
                    .map(|_| Ping {
                        range_m: rng.f64(),
                        bearing_rad: rng.f64(),
                        intensity: rng.u32(),
                    })
                    .collect(),
                grid: (0..rng.next() % 4)
                    .map(|_| (0..rng.next() % 5).map(|_| rng.u32()).collect())
                    .collect(),
                label: format!("sample \"{seq}\" \u{e9}\u{1F30A}\n"),
            }),
            Kind::Status => Value::Status(Status {
                mode: ["idle", "dive", "survey"][seq as usize % 3].to_owned(),
                battery_v: rng.f64(),
                faults: (0..seq % 3).map(|_| rng.u64()).collect(),
            }),
        }
    }
}

/// One round-trip scenario.
struct Case {
    name: &'static str,
    compression: Compression,
    chunk_size_bytes: u64,
    /// (topic, type, message count)
    topics: &'static [(&'static str, Kind, u32)],
    with_metadata: bool,
    with_attachment: bool,
}

const TOPICS: &[(&str, Kind, u32)] = &[
    ("/nav/state", Kind::Sample, 300),
    ("/sonar/pings", Kind::Sample, 250),
    ("/vehicle/status", Kind::Status, 120),
];

/// A scratch directory under the system temp dir, removed when the test passes.
struct ScratchDir(PathBuf);

impl ScratchDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir()
            .join("auv-logger-tests")
            .join(format!("{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        Self(dir)
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

fn run_metadata() -> BTreeMap<String, String> {
    BTreeMap::from([
        (
            "run_id".to_owned(),
            "2026-12-12T14-00-00Z-abc123".to_owned(),
        ),
        ("clock_mode".to_owned(), "simulated".to_owned()),
        (
            "launch_file".to_owned(),
            "[plant]\nrate_hz = 100\n# \"quoted\" \u{e9}\n".to_owned(),
        ),
    ])
}

/// Writes `case` to a file, finishes it, reads it back and compares everything exactly.
fn check(case: &Case) {
    let scratch = ScratchDir::new(case.name);
    // Parent directories do not exist yet: `create` makes them.
    let path = scratch.0.join("runs").join(case.name).join("log.mcap");
    let options = SinkOptions {
        compression: case.compression,
        chunk_size_bytes: case.chunk_size_bytes,
        profile: "auv-test".to_owned(),
        ..SinkOptions::default()
    };
    let mut sink = McapSink::create(&path, options).expect("create the log");

    let channels: Vec<ChannelId> = case
        .topics
        .iter()
        .map(|&(topic, kind, _)| match kind {
            Kind::Sample => sink.add_json_topic_for::<Sample>(topic),
            Kind::Status => sink.add_json_topic(topic, "auv.Status", &json_schema_of::<Status>()),
        })
        .collect::<Result<_, _>>()
        .expect("add topics");

    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut expected = Vec::new();
    let mut values = Vec::new();
    let max = case.topics.iter().map(|t| t.2).max().unwrap_or(0);
    for seq in 0..max.max(1) {
        for (index, (&(topic, kind, count), &channel)) in
            case.topics.iter().zip(&channels).enumerate()
        {
            if seq >= count {
                continue;
            }
            let value = Value::make(kind, seq, &mut rng);
            let log_time_ns = 1_000_000_000 + u64::from(seq) * 10_000_000 + index as u64;
            let publish_time_ns = log_time_ns - 250_000;
            match &value {
                Value::Sample(s) => sink.write_json(channel, seq, log_time_ns, publish_time_ns, s),
                Value::Status(s) => sink.write_json(channel, seq, log_time_ns, publish_time_ns, s),
            }
            .expect("write a message");
            expected.push(LoggedMessage {
                topic: topic.to_owned(),
                sequence: seq,
                log_time_ns,
                publish_time_ns,
                json: value.json(),
            });
            values.push(value);
        }
        if seq == max / 2 {
            if case.with_metadata {
                sink.add_metadata("run", run_metadata()).expect("metadata");
            }
            if case.with_attachment {
                sink.add_attachment("launch.toml", "text/plain", 5, 6, b"[plant]\n")
                    .expect("attachment");
            }
        }
    }
    if case.with_metadata {
        sink.add_metadata("empty", BTreeMap::new())
            .expect("metadata");
    }
    let summary = sink.finish().expect("finish the log");

    // Messages: exactly what was written, in the order it was written.
    let messages = read_messages(&path).expect("read messages");
    assert_eq!(messages.len(), expected.len());
    for (got, want) in messages.iter().zip(&expected) {
        assert_eq!(got, want);
    }
    // The JSON decodes back into the original values, bit for bit (also -0.0 and subnormals).
    for (got, want) in messages.iter().zip(&values) {
        let decoded = match want {
            Value::Sample(_) => Value::Sample(serde_json::from_value(got.json.clone()).unwrap()),
            Value::Status(_) => Value::Status(serde_json::from_value(got.json.clone()).unwrap()),
        };
        assert_eq!(&decoded, want);
        assert_eq!(decoded.json().to_string(), want.json().to_string());
    }

    // Summary: the counts returned by finish() are right and are what the file says.
    let file = LogFile::open(&path).expect("open the log");
    assert_eq!(file.summary().expect("summary"), summary);
    let kinds: BTreeSet<_> = case.topics.iter().map(|t| t.1 as u8).collect();
    let metadata_count = if case.with_metadata { 2 } else { 0 };
    assert_eq!(summary.message_count, expected.len() as u64);
    assert_eq!(summary.channel_count, case.topics.len() as u32);
    assert_eq!(summary.schema_count, kinds.len() as u32);
    assert_eq!(summary.metadata_count, metadata_count);
    assert_eq!(summary.attachment_count, u32::from(case.with_attachment));
    assert_eq!(
        summary.message_start_time_ns,
        expected.iter().map(|m| m.log_time_ns).min().unwrap_or(0)
    );
    assert_eq!(
        summary.message_end_time_ns,
        expected.iter().map(|m| m.log_time_ns).max().unwrap_or(0)
    );
    let per_topic: BTreeMap<String, u64> = case
        .topics
        .iter()
        .map(|&(topic, _, count)| (topic.to_owned(), u64::from(count)))
        .collect();
    assert_eq!(summary.messages_per_topic, per_topic);

    // Chunks: compressed as asked, indexed, and split by the target size.
    let bytes = std::fs::read(&path).expect("read the file");
    let raw = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert_eq!(raw.chunk_indexes.len() as u32, summary.chunk_count);
    let compression = match case.compression {
        Compression::Zstd => "zstd",
        Compression::Lz4 => "lz4",
        Compression::None => "",
    };
    let mut indexed_messages = 0;
    for chunk in &raw.chunk_indexes {
        assert_eq!(chunk.compression, compression);
        let in_chunk = raw.stream_chunk(&bytes, chunk).unwrap().count();
        // (A chunk may hold only schema and channel records, and then has no message index.)
        assert_eq!(in_chunk > 0, !chunk.message_index_offsets.is_empty());
        indexed_messages += in_chunk;
    }
    assert_eq!(
        indexed_messages,
        expected.len(),
        "messages reachable through chunk indexes"
    );
    let payload: usize = expected.iter().map(|m| m.json.to_string().len()).sum();
    // Each chunk is closed once it exceeds the target size, and by each metadata record and
    // attachment; the schema and channel records start the first chunk.
    let n = expected.len() as u64;
    let chunk_count = u64::from(summary.chunk_count);
    let min_chunks = n
        .min(payload as u64 / case.chunk_size_bytes.max(1) / 2)
        .max(1);
    assert!(
        chunk_count >= min_chunks,
        "{chunk_count} chunks for {payload} bytes of JSON at {} bytes a chunk",
        case.chunk_size_bytes
    );
    if payload as u64 * 2 < case.chunk_size_bytes {
        let closers = u64::from(metadata_count) + u64::from(case.with_attachment);
        assert!(chunk_count <= 1 + closers, "{chunk_count} chunks");
    }
    assert!(
        chunk_count <= n + 1 + 3,
        "{chunk_count} chunks for {n} messages"
    );

    // Channels: json messages, jsonschema schemas naming the type's fields.
    let logged_channels = file.channels().expect("channels");
    assert_eq!(logged_channels.len(), case.topics.len());
    for (&(topic, kind, _), channel) in case.topics.iter().zip(&logged_channels) {
        assert_eq!(channel.topic, topic);
        assert_eq!(channel.message_encoding, "json");
        assert_eq!(channel.schema_encoding.as_deref(), Some("jsonschema"));
        let (name, fields) = match kind {
            Kind::Sample => ("Sample", SAMPLE_FIELDS),
            Kind::Status => ("auv.Status", STATUS_FIELDS),
        };
        assert_eq!(channel.schema_name.as_deref(), Some(name));
        let schema = channel.schema.as_ref().expect("a parsed schema");
        assert_eq!(schema["type"], "object");
        let properties: BTreeSet<&str> = schema["properties"]
            .as_object()
            .expect("properties")
            .keys()
            .map(String::as_str)
            .collect();
        assert_eq!(properties, fields.iter().copied().collect());
    }

    // Metadata and attachments.
    let metadata = file.metadata().expect("metadata");
    if case.with_metadata {
        assert_eq!(
            metadata,
            vec![
                LoggedMetadata {
                    name: "run".to_owned(),
                    entries: run_metadata()
                },
                LoggedMetadata {
                    name: "empty".to_owned(),
                    entries: BTreeMap::new()
                },
            ]
        );
    } else {
        assert!(metadata.is_empty());
    }
    let attachments = file.attachments().expect("attachments");
    if case.with_attachment {
        assert_eq!(
            attachments,
            vec![LoggedAttachment {
                name: "launch.toml".to_owned(),
                media_type: "text/plain".to_owned(),
                log_time_ns: 5,
                create_time_ns: 6,
                data: b"[plant]\n".to_vec(),
            }]
        );
    } else {
        assert!(attachments.is_empty());
    }
}

#[test]
fn zstd_round_trip() {
    check(&Case {
        name: "zstd",
        compression: Compression::Zstd,
        chunk_size_bytes: SinkOptions::DEFAULT_CHUNK_SIZE_BYTES,
        topics: TOPICS,
        with_metadata: true,
        with_attachment: true,
    });
}

#[test]
fn zstd_small_chunks_round_trip() {
    check(&Case {
        name: "zstd-small-chunks",
        compression: Compression::Zstd,
        chunk_size_bytes: 4096,
        topics: TOPICS,
        with_metadata: true,
        with_attachment: true,
    });
}

#[test]
fn lz4_round_trip() {
    check(&Case {
        name: "lz4",
        compression: Compression::Lz4,
        chunk_size_bytes: 16 * 1024,
        topics: TOPICS,
        with_metadata: true,
        with_attachment: false,
    });
}

#[test]
fn uncompressed_round_trip() {
    check(&Case {
        name: "none",
        compression: Compression::None,
        chunk_size_bytes: 16 * 1024,
        topics: TOPICS,
        with_metadata: false,
        with_attachment: true,
    });
}

#[test]
fn single_topic_round_trip() {
    check(&Case {
        name: "single-topic",
        compression: Compression::Zstd,
        chunk_size_bytes: 1,
        topics: &[("/only", Kind::Status, 40)],
        with_metadata: false,
        with_attachment: false,
    });
}

#[test]
fn topics_without_messages_round_trip() {
    check(&Case {
        name: "no-messages",
        compression: Compression::Zstd,
        chunk_size_bytes: SinkOptions::DEFAULT_CHUNK_SIZE_BYTES,
        topics: &[("/a", Kind::Sample, 0), ("/b", Kind::Status, 0)],
        with_metadata: true,
        with_attachment: false,
    });
}

#[test]
fn default_options() {
    let options = SinkOptions::default();
    assert_eq!(options.chunk_size_bytes, 1024 * 1024);
    assert_eq!(options.compression, Compression::Zstd);
    assert_eq!(options.compression_threads, 0);
    assert_eq!(options.profile, "");
    assert_eq!(
        options.library,
        concat!("auv-logger/", env!("CARGO_PKG_VERSION"))
    );
}

#[test]
fn json_schema_names_the_fields_and_inlines_nested_types() {
    let schema = json_schema_of::<Sample>();
    assert_eq!(schema["$schema"], "http://json-schema.org/draft-07/schema#");
    assert_eq!(schema["type"], "object");
    let properties = schema["properties"].as_object().unwrap();
    let keys: Vec<&str> = properties.keys().map(String::as_str).collect();
    let mut want = SAMPLE_FIELDS.to_vec();
    want.sort_unstable();
    let mut keys_sorted = keys.clone();
    keys_sorted.sort_unstable();
    assert_eq!(keys_sorted, want);
    assert_eq!(properties["depth_m"]["type"], "number");
    assert_eq!(properties["seq"]["type"], "integer");
    assert_eq!(properties["pings"]["type"], "array");
    let ping = &properties["pings"]["items"];
    assert_eq!(ping["type"], "object");
    assert!(ping["properties"]["range_m"].is_object());
    assert!(schema.get("definitions").is_none(), "{schema:#}");
}

fn memory_sink() -> McapSink<Cursor<Vec<u8>>> {
    McapSink::new(Cursor::new(Vec::new()), SinkOptions::default()).unwrap()
}

#[test]
fn re_adding_a_topic() {
    let mut sink = memory_sink();
    let a = sink.add_json_topic_for::<Sample>("/a").unwrap();
    assert_eq!(sink.add_json_topic_for::<Sample>("/a").unwrap(), a);
    let err = sink.add_json_topic_for::<Status>("/a").unwrap_err();
    assert!(
        matches!(&err, LogError::TopicConflict { topic } if topic == "/a"),
        "{err}"
    );
    let b = sink.add_json_topic_for::<Sample>("/b").unwrap();
    assert_ne!(a, b);
    let (summary, _) = sink.finish_into_inner().unwrap();
    assert_eq!(summary.channel_count, 2);
    assert_eq!(summary.schema_count, 1);
}

#[test]
fn unknown_channel() {
    let mut other = memory_sink();
    other.add_json_topic_for::<Status>("/x").unwrap();
    let foreign = other.add_json_topic_for::<Status>("/y").unwrap();
    let mut sink = memory_sink();
    sink.add_json_topic_for::<Status>("/x").unwrap();
    let err = sink.write_json(foreign, 0, 0, 0, &1).unwrap_err();
    assert!(
        matches!(err, LogError::UnknownChannel(id) if id == foreign),
        "{err}"
    );
}

#[test]
fn serialization_errors_are_reported_and_the_sink_keeps_working() {
    let mut sink = memory_sink();
    let channel = sink
        .add_json_topic("/map", "Map", &serde_json::json!({"type": "object"}))
        .unwrap();
    let bad: BTreeMap<Vec<u8>, u32> = BTreeMap::from([(vec![1, 2], 3)]);
    let err = sink.write_json(channel, 0, 1, 1, &bad).unwrap_err();
    assert!(
        matches!(&err, LogError::Encode { topic, .. } if topic == "/map"),
        "{err}"
    );
    sink.write_json(channel, 1, 2, 2, &BTreeMap::from([("k", f64::NAN)]))
        .unwrap();
    let (summary, cursor) = sink.finish_into_inner().unwrap();
    assert_eq!(summary.message_count, 1);
    let messages = LogFile::from_bytes(cursor.into_inner()).messages().unwrap();
    // JSON has no NaN: serde_json writes it as null.
    assert_eq!(messages[0].json, serde_json::json!({"k": null}));
    assert_eq!(messages[0].sequence, 1);
}

#[test]
fn create_refuses_to_overwrite() {
    let scratch = ScratchDir::new("overwrite");
    let path = scratch.0.join("log.mcap");
    McapSink::create(&path, SinkOptions::default())
        .unwrap()
        .finish()
        .unwrap();
    let err = McapSink::create(&path, SinkOptions::default()).unwrap_err();
    match &err {
        LogError::Create { path: p, source } => {
            assert_eq!(p, &path);
            assert_eq!(source.kind(), std::io::ErrorKind::AlreadyExists);
        }
        other => panic!("unexpected error {other}"),
    }
    assert!(read_messages(&path).unwrap().is_empty());
}

#[test]
fn missing_and_damaged_files_are_errors() {
    let err = read_messages(Path::new("/nonexistent/auv-logger/log.mcap")).unwrap_err();
    assert!(matches!(err, LogError::Read { .. }), "{err}");

    let mut sink = memory_sink();
    let channel = sink.add_json_topic_for::<Status>("/s").unwrap();
    let mut rng = Rng(7);
    for seq in 0..50 {
        let Value::Status(s) = Value::make(Kind::Status, seq, &mut rng) else {
            unreachable!()
        };
        sink.write_json(channel, seq, u64::from(seq), 0, &s)
            .unwrap();
    }
    let (_, cursor) = sink.finish_into_inner().unwrap();
    let bytes = cursor.into_inner();
    for cut in [0, 8, bytes.len() / 2, bytes.len() - 1] {
        let file = LogFile::from_bytes(bytes[..cut].to_vec());
        assert!(file.messages().is_err(), "truncated at {cut}");
        assert!(file.summary().is_err(), "truncated at {cut}");
    }
}

#[test]
fn flushed_messages_are_on_disk_before_finish() {
    let scratch = ScratchDir::new("flush");
    let path = scratch.0.join("log.mcap");
    let mut sink = McapSink::create(&path, SinkOptions::default()).unwrap();
    let channel = sink.add_json_topic_for::<Status>("/s").unwrap();
    let status = Status {
        mode: "dive".to_owned(),
        battery_v: 15.5,
        faults: vec![],
    };
    for seq in 0..10 {
        sink.write_json(channel, seq, u64::from(seq), 0, &status)
            .unwrap();
    }
    sink.flush().unwrap();
    sink.write_json(channel, 10, 10, 0, &status).unwrap();

    // As if the logger were killed now: the file has no summary, but the flushed chunk is
    // complete and readable.
    let bytes = std::fs::read(&path).unwrap();
    let options = mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs;
    let readable = mcap::MessageStream::new_with_options(&bytes, options)
        .unwrap()
        .take_while(Result::is_ok)
        .count();
    assert_eq!(readable, 10);
    assert!(matches!(
        LogFile::from_bytes(bytes).summary(),
        Err(LogError::NoSummary | LogError::Mcap(_))
    ));

    let summary = sink.finish().unwrap();
    assert_eq!(summary.message_count, 11);
    assert_eq!(summary.chunk_count, 2);
    assert_eq!(read_messages(&path).unwrap().len(), 11);
}

#[test]
fn errors_are_send_and_sync() {
    fn assert_send_sync<T: Send + Sync + 'static>() {}
    assert_send_sync::<LogError>();
}
