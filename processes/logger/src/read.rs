//! The reading side, for our own tests and tools: [`read_messages`] and [`LogFile`].

use std::collections::BTreeMap;
use std::path::Path;

use mcap::read::Options;
use mcap::{MessageStream, Summary};

use crate::format::{MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::summary::LogSummary;
use crate::LogError;

/// One message read back from a log.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedMessage {
    /// The channel's topic.
    pub topic: String,
    /// The message's sequence number.
    pub sequence: u32,
    /// The message's log time in nanoseconds.
    pub log_time_ns: u64,
    /// The message's publish time in nanoseconds.
    pub publish_time_ns: u64,
    /// The decoded message.
    pub json: serde_json::Value,
}

/// One channel of a log, from its summary.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedChannel {
    /// The MCAP channel id.
    pub id: u16,
    /// The topic.
    pub topic: String,
    /// The message encoding (`json` for everything [`McapSink`](crate::McapSink) writes).
    pub message_encoding: String,
    /// The schema's name, if the channel has a schema.
    pub schema_name: Option<String>,
    /// The schema's encoding, if the channel has a schema.
    pub schema_encoding: Option<String>,
    /// The schema, parsed, if the channel has a `jsonschema` schema.
    pub schema: Option<serde_json::Value>,
}

/// One metadata record of a log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoggedMetadata {
    /// The record's name.
    pub name: String,
    /// Its key/value pairs.
    pub entries: BTreeMap<String, String>,
}

/// One attachment of a log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoggedAttachment {
    /// The attachment's name.
    pub name: String,
    /// Its media type.
    pub media_type: String,
    /// Its log time in nanoseconds.
    pub log_time_ns: u64,
    /// Its creation time in nanoseconds.
    pub create_time_ns: u64,
    /// Its contents.
    pub data: Vec<u8>,
}

/// A whole MCAP file held in memory, for reading back.
#[derive(Clone, Debug)]
pub struct LogFile {
    bytes: Vec<u8>,
}

impl LogFile {
    /// Reads the file at `path` into memory.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| LogError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self { bytes })
    }

    /// Wraps the bytes of an MCAP file.
    pub fn from_bytes(bytes: Vec<u8>) -> Self {
        Self { bytes }
    }

    /// The file's bytes.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    fn mcap_summary(&self) -> Result<Summary, LogError> {
        Summary::read(&self.bytes)?.ok_or(LogError::NoSummary)
    }

    /// Every message in file order (the order it was written), decoded from JSON. Chunk CRCs
    /// are checked; a channel whose message encoding is not `json` is an error.
    pub fn messages(&self) -> Result<Vec<LoggedMessage>, LogError> {
        self.messages_on(|_| true)
    }

    /// [`LogFile::messages`] of the topics `wanted` accepts only (the others are not decoded).
    pub fn messages_on(
        &self,
        wanted: impl Fn(&str) -> bool,
    ) -> Result<Vec<LoggedMessage>, LogError> {
        let stream =
            MessageStream::new_with_options(&self.bytes, Options::ValidateChunkCrcs.into())?;
        let mut messages = Vec::new();
        for message in stream {
            let message = message?;
            let channel = &message.channel;
            if !wanted(&channel.topic) {
                continue;
            }
            if channel.message_encoding != MESSAGE_ENCODING {
                return Err(LogError::NotJson {
                    topic: channel.topic.clone(),
                    encoding: channel.message_encoding.clone(),
                });
            }
            let json =
                serde_json::from_slice(&message.data).map_err(|source| LogError::Decode {
                    topic: channel.topic.clone(),
                    sequence: message.sequence,
                    log_time_ns: message.log_time,
                    source,
                })?;
            messages.push(LoggedMessage {
                topic: channel.topic.clone(),
                sequence: message.sequence,
                log_time_ns: message.log_time,
                publish_time_ns: message.publish_time,
                json,
            });
        }
        Ok(messages)
    }

    /// The summary counts. Fails with [`LogError::NoSummary`] if the log was not finished.
    pub fn summary(&self) -> Result<LogSummary, LogError> {
        LogSummary::from_mcap(&self.mcap_summary()?)
    }

    /// The channels listed in the summary, by channel id.
    pub fn channels(&self) -> Result<Vec<LoggedChannel>, LogError> {
        let summary = self.mcap_summary()?;
        let mut channels = Vec::with_capacity(summary.channels.len());
        for channel in summary.channels.values() {
            let (schema_name, schema_encoding, schema) = match &channel.schema {
                None => (None, None, None),
                Some(s) => {
                    let parsed = if s.encoding == SCHEMA_ENCODING {
                        let value = serde_json::from_slice(&s.data).map_err(|source| {
                            LogError::BadSchema {
                                topic: channel.topic.clone(),
                                schema_name: s.name.clone(),
                                source,
                            }
                        })?;
                        Some(value)
                    } else {
                        None
                    };
                    (Some(s.name.clone()), Some(s.encoding.clone()), parsed)
                }
            };
            channels.push(LoggedChannel {
                id: channel.id,
                topic: channel.topic.clone(),
                message_encoding: channel.message_encoding.clone(),
                schema_name,
                schema_encoding,
                schema,
            });
        }
        channels.sort_by_key(|c| c.id);
        Ok(channels)
    }

    /// The metadata records, in file order.
    pub fn metadata(&self) -> Result<Vec<LoggedMetadata>, LogError> {
        let summary = self.mcap_summary()?;
        summary
            .metadata_indexes
            .iter()
            .map(|index| {
                let record = mcap::read::metadata(&self.bytes, index)?;
                Ok(LoggedMetadata {
                    name: record.name,
                    entries: record.metadata,
                })
            })
            .collect()
    }

    /// The attachments, in file order.
    pub fn attachments(&self) -> Result<Vec<LoggedAttachment>, LogError> {
        let summary = self.mcap_summary()?;
        summary
            .attachment_indexes
            .iter()
            .map(|index| {
                let a = mcap::read::attachment(&self.bytes, index)?;
                Ok(LoggedAttachment {
                    name: a.name,
                    media_type: a.media_type,
                    log_time_ns: a.log_time,
                    create_time_ns: a.create_time,
                    data: a.data.into_owned(),
                })
            })
            .collect()
    }
}

/// Reads every message of the MCAP file at `path`, in file order, decoded from JSON.
/// Shorthand for `LogFile::open(path)?.messages()`.
pub fn read_messages(path: impl AsRef<Path>) -> Result<Vec<LoggedMessage>, LogError> {
    LogFile::open(path)?.messages()
}
