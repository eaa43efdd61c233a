//! The writing side: [`McapSink`] and its options.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::fs::{self, File};
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use serde::Serialize;

use crate::format::{ChannelId, MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::summary::LogSummary;
use crate::{json_schema_of, LogError};

/// How chunks are compressed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Compression {
    /// Zstandard (the default).
    #[default]
    Zstd,
    /// LZ4 frames.
    Lz4,
    /// Chunks are stored uncompressed.
    None,
}

/// Options for a [`McapSink`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SinkOptions {
    /// Target uncompressed size of a chunk in bytes: a chunk is closed and compressed as soon as
    /// it holds more than this. Default 1 MiB ([`SinkOptions::DEFAULT_CHUNK_SIZE_BYTES`]).
    /// Data in the open chunk is not in the file until the chunk closes or [`McapSink::flush`]
    /// is called, so a writer that must survive being killed should flush regularly.
    pub chunk_size_bytes: u64,
    /// Chunk compression. Default [`Compression::Zstd`].
    pub compression: Compression,
    /// The compressor's level: for zstd 1 (its fastest standard level, which keeps up with a
    /// lockstep run many hundred times faster than real time on one CPU) up to 22; 0 is the
    /// library's default (3 for zstd). Default [`SinkOptions::DEFAULT_COMPRESSION_LEVEL`].
    pub compression_level: u32,
    /// Number of zstd worker threads; 0 compresses on the calling thread. Default 0 (the
    /// logger shares the vehicle's CPUs with the control loop). Ignored unless zstd is used.
    pub compression_threads: u32,
    /// The MCAP header's profile. Default empty (no well-known profile applies to JSON logs).
    pub profile: String,
    /// The MCAP header's library string. Default `auv-logger/<version>`
    /// ([`SinkOptions::DEFAULT_LIBRARY`]).
    pub library: String,
}

impl SinkOptions {
    /// The default target chunk size: 1 MiB.
    pub const DEFAULT_CHUNK_SIZE_BYTES: u64 = 1024 * 1024;
    /// The default compression level: zstd's fastest standard level.
    pub const DEFAULT_COMPRESSION_LEVEL: u32 = 1;
    /// The default library string written into the MCAP header.
    pub const DEFAULT_LIBRARY: &'static str = concat!("auv-logger/", env!("CARGO_PKG_VERSION"));

    pub(crate) fn to_write_options(&self) -> WriteOptions {
        let compression = match self.compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        };
        // Everything not set here keeps mcap's defaults: chunked, with message indexes, chunk
        // indexes, statistics, summary offsets, metadata/attachment indexes and all CRCs.
        WriteOptions::new()
            .compression(compression)
            .compression_level(self.compression_level)
            .chunk_size(Some(self.chunk_size_bytes))
            .compression_threads(self.compression_threads)
            .profile(self.profile.clone())
            .library(self.library.clone())
    }
}

impl Default for SinkOptions {
    fn default() -> Self {
        Self {
            chunk_size_bytes: Self::DEFAULT_CHUNK_SIZE_BYTES,
            compression: Compression::Zstd,
            compression_level: Self::DEFAULT_COMPRESSION_LEVEL,
            compression_threads: 0,
            profile: String::new(),
            library: Self::DEFAULT_LIBRARY.to_owned(),
        }
    }
}

#[derive(Debug)]
struct ChannelInfo {
    topic: String,
    schema_name: String,
    schema: Vec<u8>,
}

/// Writes JSON topics into an MCAP file: chunked, compressed, with message indexes, chunk
/// indexes, statistics and a summary section.
///
/// Call [`McapSink::finish`] to write the summary and footer and learn whether that succeeded.
/// (Dropping an unfinished sink still finishes the file, but any error is lost.)
pub struct McapSink<W: Write + Seek> {
    writer: Writer<W>,
    channels: BTreeMap<u16, ChannelInfo>,
    topics: HashMap<String, ChannelId>,
    buffer: Vec<u8>,
}

impl<W: Write + Seek> fmt::Debug for McapSink<W> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("McapSink")
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl McapSink<BufWriter<File>> {
    /// Creates the file at `path` (and any missing parent directories) and starts a log in it.
    ///
    /// Refuses to overwrite: if the file already exists this fails with [`LogError::Create`]
    /// (its `source` has kind [`std::io::ErrorKind::AlreadyExists`]).
    pub fn create(path: &Path, options: SinkOptions) -> Result<Self, LogError> {
        if let Some(parent) = path.parent() {
            if !parent.as_os_str().is_empty() {
                fs::create_dir_all(parent).map_err(|source| LogError::Create {
                    path: parent.to_path_buf(),
                    source,
                })?;
            }
        }
        let file = File::create_new(path).map_err(|source| LogError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        Self::new(BufWriter::new(file), options)
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// Starts a log in `writer` at its current position (normally the start of an empty stream).
    pub fn new(writer: W, options: SinkOptions) -> Result<Self, LogError> {
        let writer = options.to_write_options().create(writer)?;
        Ok(Self {
            writer,
            channels: BTreeMap::new(),
            topics: HashMap::new(),
            buffer: Vec::with_capacity(4096),
        })
    }

    /// Adds a topic whose messages are JSON (`json` message encoding) described by a JSON
    /// schema (`jsonschema` schema encoding) called `schema_name`.
    ///
    /// Adding the same topic again with the same schema name and schema returns the same
    /// channel; with a different one it fails with [`LogError::TopicConflict`].
    pub fn add_json_topic(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &serde_json::Value,
    ) -> Result<ChannelId, LogError> {
        let schema_bytes = serde_json::to_vec(schema).map_err(|source| LogError::Schema {
            topic: topic.to_owned(),
            source,
        })?;
        if let Some(&id) = self.topics.get(topic) {
            let same = self
                .channels
                .get(&id.0)
                .is_some_and(|c| c.schema_name == schema_name && c.schema == schema_bytes);
            return if same {
                Ok(id)
            } else {
                Err(LogError::TopicConflict {
                    topic: topic.to_owned(),
                })
            };
        }
        let schema_id = self
            .writer
            .add_schema(schema_name, SCHEMA_ENCODING, &schema_bytes)?;
        let channel_id =
            self.writer
                .add_channel(schema_id, topic, MESSAGE_ENCODING, &BTreeMap::new())?;
        let id = ChannelId(channel_id);
        self.channels.insert(
            channel_id,
            ChannelInfo {
                topic: topic.to_owned(),
                schema_name: schema_name.to_owned(),
                schema: schema_bytes,
            },
        );
        self.topics.insert(topic.to_owned(), id);
        Ok(id)
    }

    /// [`McapSink::add_json_topic`] with the schema [`json_schema_of::<T>()`](json_schema_of)
    /// named after the type (`T::schema_name()`).
    pub fn add_json_topic_for<T: schemars::JsonSchema>(
        &mut self,
        topic: &str,
    ) -> Result<ChannelId, LogError> {
        self.add_json_topic(topic, &T::schema_name(), &json_schema_of::<T>())
    }

    /// Serializes `value` to JSON (into a buffer reused across calls) and writes it as a message
    /// on `channel`.
    ///
    /// Note that JSON has no NaN or infinity: serde_json writes non-finite floats as `null`.
    pub fn write_json<T: Serialize + ?Sized>(
        &mut self,
        channel: ChannelId,
        sequence: u32,
        log_time_ns: u64,
        publish_time_ns: u64,
        value: &T,
    ) -> Result<(), LogError> {
        let Some(info) = self.channels.get(&channel.0) else {
            return Err(LogError::UnknownChannel(channel));
        };
        self.buffer.clear();
        serde_json::to_writer(&mut self.buffer, value).map_err(|source| LogError::Encode {
            topic: info.topic.clone(),
            source,
        })?;
        let header = MessageHeader {
            channel_id: channel.0,
            sequence,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        self.writer.write_to_known_channel(&header, &self.buffer)?;
        Ok(())
    }

    /// Writes a metadata record (for example the launch file, the run id, the clock mode).
    /// This closes the current chunk.
    pub fn add_metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        self.writer.write_metadata(&Metadata {
            name: name.to_owned(),
            metadata: entries,
        })?;
        Ok(())
    }

    /// Writes an attachment (a named file, e.g. the launch file as text). This closes the
    /// current chunk.
    pub fn add_attachment(
        &mut self,
        name: &str,
        media_type: &str,
        log_time_ns: u64,
        create_time_ns: u64,
        data: &[u8],
    ) -> Result<(), LogError> {
        self.writer.attach(&Attachment {
            log_time: log_time_ns,
            create_time: create_time_ns,
            name: name.to_owned(),
            media_type: media_type.to_owned(),
            data: data.into(),
        })?;
        Ok(())
    }

    /// Closes the current chunk (even if it is smaller than the target size) and flushes the
    /// underlying writer, so everything written so far is in the file. Call it about once a
    /// second to bound what a killed logger loses.
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.writer.flush()?;
        Ok(())
    }

    /// Closes the last chunk, writes the summary section (schemas, channels, statistics, chunk,
    /// metadata and attachment indexes) and the footer, flushes, and returns the summary counts.
    pub fn finish(self) -> Result<LogSummary, LogError> {
        self.finish_into_inner().map(|(summary, _)| summary)
    }

    /// [`McapSink::finish`], also handing back the underlying writer (e.g. to `sync_all` a
    /// file or take the bytes out of a `Cursor`).
    pub fn finish_into_inner(mut self) -> Result<(LogSummary, W), LogError> {
        let summary = self.writer.finish()?;
        let mut inner = self.writer.into_inner();
        inner.flush()?;
        Ok((LogSummary::from_mcap(&summary)?, inner))
    }
}
