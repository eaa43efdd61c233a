//! The autopilot's configuration.
