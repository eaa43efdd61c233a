//! The planner's configuration.
