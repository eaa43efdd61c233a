//! Foxglove's well-known message types, so a person sees a run in Foxglove: `foxglove.Log`
//! ([`LogLine`]) for the run's events in the Log panel, and for the 3D panel
//! `foxglove.SceneUpdate` ([`SceneUpdate`] of [`SceneEntity`]s made of arrows, spheres, lines
//! and texts), `foxglove.FrameTransform` ([`FrameTransform`]) and `foxglove.PoseInFrame`
//! ([`PoseInFrame`]), with their parts in [`geometry`] and [`entity`]. Field names are
//! Foxglove's. Each type's JSON schema ([`log_schema`], [`scene_update_schema`],
//! [`frame_transform_schema`], [`pose_in_frame_schema`]) is derived from the type itself
//! (`schemars::JsonSchema`), so a field added to a message is in its schema too; the titles and
//! descriptions (the types' and fields' doc comments) are those of Foxglove's schema
//! repository. Only where the wire form is not what schemars derives is a schema written by
//! hand: Foxglove's enums ([`LogLevel`], [`LineType`], [`DeletionType`]) are integers whose
//! schema names each value.

mod common;
pub mod entity;
pub mod geometry;

#[cfg(test)]
mod tests;

pub use common::{FoxgloveDuration, FoxgloveTime};
pub use entity::{
    ArrowPrimitive, CubePrimitive, CylinderPrimitive, DeletionType, FrameTransform, LinePrimitive,
    LineType, ModelPrimitive, PoseInFrame, SceneEntity, SceneEntityDeletion, SceneUpdate,
    SpherePrimitive, TextPrimitive, TriangleListPrimitive,
};
pub use geometry::{Color, KeyValuePair, Point3, Pose, Quaternion, Vector3};

use common::foxglove_enum;

use crate::json_schema_of;
use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;

/// The schema name Foxglove recognises.
pub const LOG_SCHEMA_NAME: &str = "foxglove.Log";
/// The schema name of [`SceneUpdate`].
pub const SCENE_UPDATE_SCHEMA_NAME: &str = "foxglove.SceneUpdate";
/// The schema name of [`FrameTransform`].
pub const FRAME_TRANSFORM_SCHEMA_NAME: &str = "foxglove.FrameTransform";
/// The schema name of [`PoseInFrame`].
pub const POSE_IN_FRAME_SCHEMA_NAME: &str = "foxglove.PoseInFrame";

/// The JSON schema of `foxglove.Log`, derived from [`LogLine`].
pub fn log_schema() -> Value {
    json_schema_of::<LogLine>()
}

/// The JSON schema of `foxglove.SceneUpdate`, derived from [`SceneUpdate`].
pub fn scene_update_schema() -> Value {
    json_schema_of::<SceneUpdate>()
}

/// The JSON schema of `foxglove.FrameTransform`, derived from [`FrameTransform`].
pub fn frame_transform_schema() -> Value {
    json_schema_of::<FrameTransform>()
}

/// The JSON schema of `foxglove.PoseInFrame`, derived from [`PoseInFrame`].
pub fn pose_in_frame_schema() -> Value {
    json_schema_of::<PoseInFrame>()
}

// The doc comments of the message types and their fields are their schemas' descriptions,
// hence Foxglove's wording; notes for Rust readers are `//` comments.

foxglove_enum! {
    /// `foxglove.LogLevel`.
    LogLevel = "foxglove.LogLevel" {
        Unknown = 0 => "UNKNOWN",
        Debug = 1 => "DEBUG",
        Info = 2 => "INFO",
        Warning = 3 => "WARNING",
        Error = 4 => "ERROR",
        Fatal = 5 => "FATAL",
    }
}

/// A log message
// One `foxglove.Log` message.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Log")]
pub struct LogLine {
    /// Timestamp of log message
    pub timestamp: FoxgloveTime,
    /// Log level
    pub level: LogLevel,
    /// Log message
    pub message: String,
    /// Process or node name
    // The process the line is about.
    pub name: String,
    /// Filename
    pub file: String,
    /// Line number in the file
    pub line: u32,
}
