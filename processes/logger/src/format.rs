//! What the writing and the reading side agree on: the encodings of every channel and a
//! channel's id ([`ChannelId`]).

use std::fmt;

/// The schema encoding of every channel added by [`McapSink::add_json_topic`].
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// The message encoding of every channel added by [`McapSink::add_json_topic`].
pub const MESSAGE_ENCODING: &str = "json";

/// A channel of a [`McapSink`], as returned by [`McapSink::add_json_topic`]. It is only
/// meaningful for the sink that returned it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ChannelId(pub(crate) u16);

impl ChannelId {
    /// The MCAP channel id.
    pub fn get(self) -> u16 {
        self.0
    }
}

impl fmt::Display for ChannelId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}
