//! Foxglove's 3D scene types: [`SceneUpdate`] of [`SceneEntityDeletion`]s and [`SceneEntity`]s
//! made of primitives ([`ArrowPrimitive`], [`SpherePrimitive`], [`LinePrimitive`],
//! [`TextPrimitive`], and the kinds the log leaves empty), [`FrameTransform`] and
//! [`PoseInFrame`]. Doc comments are the schemas' descriptions.

use super::common::{foxglove_enum, FoxgloveDuration, FoxgloveTime};
use super::geometry::{Color, KeyValuePair, Point3, Pose, Quaternion, Vector3};
use schemars::gen::SchemaGenerator;
use schemars::schema::{InstanceType, Schema, SchemaObject};
use schemars::JsonSchema;
use serde::Serialize;

/// A primitive representing an arrow
// Points along the +x axis of its pose.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.ArrowPrimitive")]
pub struct ArrowPrimitive {
    /// Position of the primitive's center and orientation
    pub pose: Pose,
    /// Length of the arrow shaft
    pub shaft_length: f64,
    /// Diameter of the arrow shaft
    pub shaft_diameter: f64,
    /// Length of the arrow head
    pub head_length: f64,
    /// Diameter of the arrow head
    pub head_diameter: f64,
    /// Color of the primitive
    pub color: Color,
}

/// A primitive representing a cube or rectangular prism
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.CubePrimitive")]
pub struct CubePrimitive {
    /// Position of the primitive's center and orientation
    pub pose: Pose,
    /// Size along each axis
    pub size: Vector3,
    /// Color of the primitive
    pub color: Color,
}

/// A primitive representing a sphere or ellipsoid
// `size` is the diameter along each axis.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SpherePrimitive")]
pub struct SpherePrimitive {
    /// Position of the primitive's center and orientation
    pub pose: Pose,
    /// Size along each axis
    pub size: Vector3,
    /// Color of the primitive
    pub color: Color,
}

/// A primitive representing a cylinder, elliptic cylinder, or truncated cone
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.CylinderPrimitive")]
pub struct CylinderPrimitive {
    /// Position of the primitive's center and orientation
    pub pose: Pose,
    /// Size of the cylinder's bounding box
    pub size: Vector3,
    /// 0-1, ratio of the diameter of the cylinder's bottom face
    pub bottom_scale: f64,
    /// 0-1, ratio of the diameter of the cylinder's top face
    pub top_scale: f64,
    /// Color of the primitive
    pub color: Color,
}

foxglove_enum! {
    /// `foxglove.LineType`.
    LineType = "foxglove.LineType" {
        LineStrip = 0 => "LINE_STRIP",
        LineLoop = 1 => "LINE_LOOP",
        LineList = 2 => "LINE_LIST",
    }
}

/// A primitive representing a series of points connected by lines
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.LinePrimitive")]
pub struct LinePrimitive {
    /// Drawing primitive to use for lines
    #[serde(rename = "type")]
    pub line_type: LineType,
    /// Origin of lines relative to reference frame
    pub pose: Pose,
    /// Line thickness
    // m, pixels when `scale_invariant`.
    #[schemars(range(min = 0))]
    pub thickness: f64,
    /// Indicates whether `thickness` is a fixed size in screen pixels (true), or specified in
    /// world coordinates and scales with distance from the camera (false)
    pub scale_invariant: bool,
    /// Points along the line
    pub points: Vec<Point3>,
    /// Solid color to use for the whole line. One of `color` or `colors` must be provided.
    pub color: Color,
    /// Per-point colors (if specified, must have the same length as `points`). One of `color`
    /// or `colors` must be provided.
    // Empty: `color` for all.
    pub colors: Vec<Color>,
    /// Indices into the `points` and `colors` attribute arrays
    // Empty: in order.
    pub indices: Vec<u32>,
}

/// A primitive representing a set of triangles or a surface tiled by triangles
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.TriangleListPrimitive")]
pub struct TriangleListPrimitive {
    /// Origin of triangles relative to reference frame
    pub pose: Pose,
    /// Vertices to use for triangles, interpreted as a list of triples (0-1-2, 3-4-5, ...)
    pub points: Vec<Point3>,
    /// Solid color to use for the whole shape
    pub color: Color,
    /// Per-vertex colors
    pub colors: Vec<Color>,
    /// Indices into the `points` and `colors` attribute arrays
    pub indices: Vec<u32>,
}

/// A primitive representing a text label
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.TextPrimitive")]
pub struct TextPrimitive {
    /// Position of the center of the text box and orientation of the text
    pub pose: Pose,
    /// Whether the text should respect `pose.orientation` (false) or always face the camera
    /// (true)
    pub billboard: bool,
    /// Font size (height of one line of text)
    pub font_size: f64,
    /// Indicates whether `font_size` is a fixed size in screen pixels (true), or specified in
    /// world coordinates and scales with distance from the camera (false)
    pub scale_invariant: bool,
    /// Color of the text
    pub color: Color,
    /// Text
    pub text: String,
}

/// A primitive representing a 3D model file loaded from an external URL or embedded data
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.ModelPrimitive")]
pub struct ModelPrimitive {
    /// Origin of model relative to reference frame
    pub pose: Pose,
    /// Scale factor to apply to the model along each axis
    pub scale: Vector3,
    /// Solid color to use for the whole model if `override_color` is true.
    pub color: Color,
    /// Whether to use the color specified in `color` instead of any materials embedded in the
    /// original model.
    pub override_color: bool,
    /// URL pointing to model file. One of `url` or `data` should be provided.
    pub url: String,
    /// [Media type](https://developer.mozilla.org/en-US/docs/Web/HTTP/Basics_of_HTTP/MIME_types)
    /// of embedded model (e.g. `model/gltf-binary`).
    pub media_type: String,
    /// Embedded model. One of `url` or `data` should be provided.
    // The model's bytes, base64-encoded, as Foxglove's JSON carries bytes.
    #[schemars(schema_with = "base64_schema")]
    pub data: String,
}

/// A string of base64-encoded bytes.
fn base64_schema(_: &mut SchemaGenerator) -> Schema {
    let mut schema = SchemaObject {
        instance_type: Some(InstanceType::String.into()),
        ..SchemaObject::default()
    };
    schema
        .extensions
        .insert("contentEncoding".to_owned(), "base64".into());
    Schema::Object(schema)
}

/// A visual element in a 3D scene. An entity may be composed of multiple primitives which all
/// share the same frame of reference.
// The primitive kinds this log does not use (cubes, cylinders, triangles, models) are written as
// the empty arrays the schema requires.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SceneEntity")]
pub struct SceneEntity {
    /// Timestamp of the entity
    pub timestamp: FoxgloveTime,
    /// Frame of reference
    pub frame_id: String,
    /// Identifier for the entity. A entity will replace any prior entity on the same topic with
    /// the same `id`.
    pub id: String,
    /// Length of time (relative to `timestamp`) after which the entity should be automatically
    /// removed. Zero value indicates the entity should remain visible until it is replaced or
    /// deleted.
    pub lifetime: FoxgloveDuration,
    /// Whether the entity should keep its location in the fixed frame (false) or follow the
    /// frame specified in `frame_id` as it moves relative to the fixed frame (true)
    pub frame_locked: bool,
    /// Additional user-provided metadata associated with the entity. Keys must be unique.
    pub metadata: Vec<KeyValuePair>,
    /// Arrow primitives
    pub arrows: Vec<ArrowPrimitive>,
    /// Cube primitives
    pub cubes: Vec<CubePrimitive>,
    /// Sphere primitives
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinder primitives
    pub cylinders: Vec<CylinderPrimitive>,
    /// Line primitives
    pub lines: Vec<LinePrimitive>,
    /// Triangle list primitives
    pub triangles: Vec<TriangleListPrimitive>,
    /// Text primitives
    pub texts: Vec<TextPrimitive>,
    /// Model primitives
    pub models: Vec<ModelPrimitive>,
}

impl SceneEntity {
    /// An entity with no primitives yet, kept until replaced.
    pub fn new(timestamp: FoxgloveTime, frame_id: &str, id: &str) -> SceneEntity {
        SceneEntity {
            timestamp,
            frame_id: frame_id.to_string(),
            id: id.to_string(),
            lifetime: FoxgloveDuration::default(),
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

foxglove_enum! {
    /// `foxglove.SceneEntityDeletionType`.
    DeletionType = "foxglove.SceneEntityDeletionType" {
        MatchingId = 0 => "MATCHING_ID",
        All = 1 => "ALL",
    }
}

/// Command to remove previously published entities
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SceneEntityDeletion")]
pub struct SceneEntityDeletion {
    /// Timestamp of the deletion. Only matching entities earlier than this timestamp will be
    /// deleted.
    pub timestamp: FoxgloveTime,
    /// Type of deletion action to perform
    #[serde(rename = "type")]
    pub deletion_type: DeletionType,
    /// Identifier which must match if `type` is `MATCHING_ID`.
    pub id: String,
}

/// An update to the entities displayed in a 3D scene
// Deletions first, then the entities added or replaced.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.SceneUpdate")]
pub struct SceneUpdate {
    /// Scene entities to delete
    pub deletions: Vec<SceneEntityDeletion>,
    /// Scene entities to add or replace
    pub entities: Vec<SceneEntity>,
}

/// A transform between two reference frames in 3D space
// Where the child frame is in the parent frame.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.FrameTransform")]
pub struct FrameTransform {
    /// Timestamp of transform
    pub timestamp: FoxgloveTime,
    /// Name of the parent frame
    pub parent_frame_id: String,
    /// Name of the child frame
    pub child_frame_id: String,
    /// Translation component of the transform, representing the position of the child frame's
    /// origin in the parent frame.
    pub translation: Vector3,
    /// Rotation component of the transform, representing the orientation of the child frame in
    /// the parent frame
    pub rotation: Quaternion,
}

/// A timestamped pose for an object or reference frame in 3D space
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.PoseInFrame")]
pub struct PoseInFrame {
    /// Timestamp of pose
    pub timestamp: FoxgloveTime,
    /// Frame of reference for pose position and orientation
    pub frame_id: String,
    /// Pose in 3D space
    pub pose: Pose,
}
