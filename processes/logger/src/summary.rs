//! The counts of a finished log: [`LogSummary`].

use std::collections::BTreeMap;

use mcap::Summary;

use crate::error::LogError;

/// The counts of a finished log, from its summary statistics. Returned by
/// [`McapSink::finish`](crate::McapSink::finish) and [`LogFile::summary`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LogSummary {
    /// Number of messages.
    pub message_count: u64,
    /// Number of schemas.
    pub schema_count: u32,
    /// Number of channels.
    pub channel_count: u32,
    /// Number of chunks.
    pub chunk_count: u32,
    /// Number of metadata records.
    pub metadata_count: u32,
    /// Number of attachments.
    pub attachment_count: u32,
    /// Earliest message log time (0 if there are no messages).
    pub message_start_time_ns: u64,
    /// Latest message log time (0 if there are no messages).
    pub message_end_time_ns: u64,
    /// Messages per topic, for every topic with a channel (including topics with none).
    pub messages_per_topic: BTreeMap<String, u64>,
}

impl LogSummary {
    pub(crate) fn from_mcap(summary: &Summary) -> Result<Self, LogError> {
        let stats = summary.stats.as_ref().ok_or(LogError::NoSummary)?;
        let mut messages_per_topic = BTreeMap::new();
        for (id, channel) in &summary.channels {
            let count = stats.channel_message_counts.get(id).copied().unwrap_or(0);
            *messages_per_topic.entry(channel.topic.clone()).or_insert(0) += count;
        }
        Ok(Self {
            message_count: stats.message_count,
            schema_count: u32::from(stats.schema_count),
            channel_count: stats.channel_count,
            chunk_count: stats.chunk_count,
            metadata_count: stats.metadata_count,
            attachment_count: stats.attachment_count,
            message_start_time_ns: stats.message_start_time,
            message_end_time_ns: stats.message_end_time,
            messages_per_topic,
        })
    }
}
