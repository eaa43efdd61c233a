//! The sonar's configuration.
