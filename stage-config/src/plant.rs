//! The plant's configuration.
