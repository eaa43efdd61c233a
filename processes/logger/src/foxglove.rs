//! Foxglove's well-known message types, so a person sees a run in Foxglove: `foxglove.Log`
//! ([`LogLine`]) for the run's events in the Log panel, and for the 3D panel
//! `foxglove.SceneUpdate` ([`SceneUpdate`] of [`SceneEntity`]s made of arrows, spheres, lines
//! and texts), `foxglove.FrameTransform` ([`FrameTransform`]) and `foxglove.PoseInFrame`
//! ([`PoseInFrame`]). Field names are Foxglove's; each type's JSON schema ([`log_schema`],
//! [`scene_update_schema`], [`frame_transform_schema`], [`pose_in_frame_schema`]) is written
//! from the definitions in Foxglove's schema repository.

use serde::Serialize;
use serde_json::{json, Value};

/// The schema name Foxglove recognises.
pub const LOG_SCHEMA_NAME: &str = "foxglove.Log";

/// A time as Foxglove writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FoxgloveTime {
    pub sec: u32,
    pub nsec: u32,
}

impl FoxgloveTime {
    pub fn from_ns(ns: u64) -> FoxgloveTime {
        FoxgloveTime {
            sec: (ns / 1_000_000_000).min(u64::from(u32::MAX)) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `foxglove.LogLevel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    Info = 2,
    Warning = 3,
    Error = 4,
    Fatal = 5,
}

impl Serialize for LogLevel {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u8(*self as u8)
    }
}

/// One `foxglove.Log` message.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogLine {
    pub timestamp: FoxgloveTime,
    pub level: LogLevel,
    pub message: String,
    /// The process the line is about.
    pub name: String,
    pub file: String,
    pub line: u32,
}

/// The JSON schema of `foxglove.Log` (the fields and types of Foxglove's definition).
pub fn log_schema() -> serde_json::Value {
    serde_json::json!({
        "title": LOG_SCHEMA_NAME,
        "description": "A log message",
        "type": "object",
        "properties": {
            "timestamp": {
                "type": "object",
                "title": "time",
                "properties": {
                    "sec": { "type": "integer", "minimum": 0 },
                    "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
                },
                "description": "Timestamp of log message"
            },
            "level": {
                "title": "foxglove.LogLevel",
                "description": "Log level",
                "oneOf": [
                    { "title": "UNKNOWN", "const": 0 },
                    { "title": "DEBUG", "const": 1 },
                    { "title": "INFO", "const": 2 },
                    { "title": "WARNING", "const": 3 },
                    { "title": "ERROR", "const": 4 },
                    { "title": "FATAL", "const": 5 }
                ]
            },
            "message": { "type": "string", "description": "Log message" },
            "name": { "type": "string", "description": "Process or node name" },
            "file": { "type": "string", "description": "Filename" },
            "line": { "type": "integer", "minimum": 0, "description": "Line number in the file" }
        }
    })
}

/// The schema name of [`SceneUpdate`].
pub const SCENE_UPDATE_SCHEMA_NAME: &str = "foxglove.SceneUpdate";
/// The schema name of [`FrameTransform`].
pub const FRAME_TRANSFORM_SCHEMA_NAME: &str = "foxglove.FrameTransform";
/// The schema name of [`PoseInFrame`].
pub const POSE_IN_FRAME_SCHEMA_NAME: &str = "foxglove.PoseInFrame";

/// A length of time as Foxglove writes it (`duration`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct FoxgloveDuration {
    pub sec: i32,
    pub nsec: u32,
}

/// `foxglove.Vector3` (also used for `foxglove.Point3`, which has the same fields).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl Pose {
    /// At `position`, not rotated.
    pub fn at(position: Vector3) -> Pose {
        Pose {
            position,
            orientation: Quaternion::IDENTITY,
        }
    }
}

/// `foxglove.Color`, components in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct KeyValuePair {
    pub key: String,
    pub value: String,
}

/// `foxglove.ArrowPrimitive`: points along the +x axis of its pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    pub pose: Pose,
    pub shaft_length: f64,
    pub shaft_diameter: f64,
    pub head_length: f64,
    pub head_diameter: f64,
    pub color: Color,
}

/// `foxglove.SpherePrimitive`: `size` is the diameter along each axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpherePrimitive {
    pub pose: Pose,
    pub size: Vector3,
    pub color: Color,
}

/// `foxglove.LineType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineType {
    LineStrip = 0,
    LineLoop = 1,
    LineList = 2,
}

impl Serialize for LineType {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u8(*self as u8)
    }
}

/// `foxglove.LinePrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    #[serde(rename = "type")]
    pub line_type: LineType,
    pub pose: Pose,
    /// Width, m (pixels when `scale_invariant`).
    pub thickness: f64,
    pub scale_invariant: bool,
    pub points: Vec<Vector3>,
    pub color: Color,
    /// Per-point colours (empty: `color` for all).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: in order).
    pub indices: Vec<u32>,
}

/// `foxglove.TextPrimitive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextPrimitive {
    pub pose: Pose,
    pub billboard: bool,
    pub font_size: f64,
    pub scale_invariant: bool,
    pub color: Color,
    pub text: String,
}

/// `foxglove.SceneEntity`. The primitive kinds this log does not use (cubes, cylinders,
/// triangles, models) are written as the empty arrays the schema requires.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    pub timestamp: FoxgloveTime,
    pub frame_id: String,
    /// Replaces the entity of the same id on the same topic.
    pub id: String,
    /// Zero: until replaced or deleted.
    pub lifetime: FoxgloveDuration,
    pub frame_locked: bool,
    pub metadata: Vec<KeyValuePair>,
    pub arrows: Vec<ArrowPrimitive>,
    pub cubes: Vec<Value>,
    pub spheres: Vec<SpherePrimitive>,
    pub cylinders: Vec<Value>,
    pub lines: Vec<LinePrimitive>,
    pub triangles: Vec<Value>,
    pub texts: Vec<TextPrimitive>,
    pub models: Vec<Value>,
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

/// `foxglove.SceneEntityDeletionType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeletionType {
    MatchingId = 0,
    All = 1,
}

impl Serialize for DeletionType {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u8(*self as u8)
    }
}

/// `foxglove.SceneEntityDeletion`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntityDeletion {
    pub timestamp: FoxgloveTime,
    #[serde(rename = "type")]
    pub deletion_type: DeletionType,
    pub id: String,
}

/// `foxglove.SceneUpdate`: deletions first, then the entities added or replaced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneUpdate {
    pub deletions: Vec<SceneEntityDeletion>,
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.FrameTransform`: where the child frame is in the parent frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransform {
    pub timestamp: FoxgloveTime,
    pub parent_frame_id: String,
    pub child_frame_id: String,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `foxglove.PoseInFrame`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseInFrame {
    pub timestamp: FoxgloveTime,
    pub frame_id: String,
    pub pose: Pose,
}

fn time_schema(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description
    })
}

fn duration_schema(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": { "type": "integer" },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description
    })
}

fn numbers_schema(title: &str, description: &str, fields: &[&str]) -> Value {
    let properties: serde_json::Map<String, Value> = fields
        .iter()
        .map(|f| {
            (
                f.to_string(),
                json!({ "type": "number", "description": format!("{f} component") }),
            )
        })
        .collect();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": fields
    })
}

fn vector3_schema(description: &str) -> Value {
    numbers_schema("foxglove.Vector3", description, &["x", "y", "z"])
}

fn point3_schema(description: &str) -> Value {
    numbers_schema("foxglove.Point3", description, &["x", "y", "z"])
}

fn quaternion_schema(description: &str) -> Value {
    numbers_schema("foxglove.Quaternion", description, &["x", "y", "z", "w"])
}

fn color_schema(description: &str) -> Value {
    numbers_schema("foxglove.Color", description, &["r", "g", "b", "a"])
}

fn pose_schema(description: &str) -> Value {
    json!({
        "title": "foxglove.Pose",
        "description": description,
        "type": "object",
        "properties": {
            "position": vector3_schema("Point denoting position in 3D space"),
            "orientation": quaternion_schema("Quaternion denoting orientation in 3D space")
        },
        "required": ["position", "orientation"]
    })
}

/// An object schema titled `title` whose every property is required.
fn object_schema(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|p| p.keys().cloned().collect())
        .unwrap_or_default();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required
    })
}

fn array_of(items: Value, description: &str) -> Value {
    json!({ "type": "array", "items": items, "description": description })
}

fn enum_schema(title: &str, description: &str, values: &[&str]) -> Value {
    let one_of: Vec<Value> = values
        .iter()
        .enumerate()
        .map(|(i, v)| json!({ "title": v, "const": i }))
        .collect();
    json!({ "title": title, "description": description, "oneOf": one_of })
}

fn scene_entity_schema() -> Value {
    let pose = || pose_schema("Position of the primitive's center and orientation");
    let color = || color_schema("Color of the primitive");
    let indices = || {
        array_of(
            json!({ "type": "integer", "minimum": 0 }),
            "Indices into the `points` and `colors` attribute arrays",
        )
    };
    let arrow = object_schema(
        "foxglove.ArrowPrimitive",
        "A primitive representing an arrow",
        json!({
            "pose": pose(),
            "shaft_length": { "type": "number", "description": "Length of the arrow shaft" },
            "shaft_diameter": { "type": "number", "description": "Diameter of the arrow shaft" },
            "head_length": { "type": "number", "description": "Length of the arrow head" },
            "head_diameter": { "type": "number", "description": "Diameter of the arrow head" },
            "color": color()
        }),
    );
    let sized = |title: &str, description: &str| {
        object_schema(
            title,
            description,
            json!({ "pose": pose(), "size": vector3_schema("Size along each axis"), "color": color() }),
        )
    };
    let cylinder = object_schema(
        "foxglove.CylinderPrimitive",
        "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        json!({
            "pose": pose(),
            "size": vector3_schema("Size of the cylinder's bounding box"),
            "bottom_scale": { "type": "number", "description": "0-1, ratio of the diameter of the cylinder's bottom face" },
            "top_scale": { "type": "number", "description": "0-1, ratio of the diameter of the cylinder's top face" },
            "color": color()
        }),
    );
    let line = object_schema(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        json!({
            "type": enum_schema("foxglove.LineType", "Drawing primitive to use for lines", &["LINE_STRIP", "LINE_LOOP", "LINE_LIST"]),
            "pose": pose_schema("Origin of lines relative to reference frame"),
            "thickness": { "type": "number", "minimum": 0, "description": "Line thickness" },
            "scale_invariant": { "type": "boolean", "description": "Indicates whether `thickness` is a fixed size in screen pixels (true), or specified in world coordinates and scales with distance from the camera (false)" },
            "points": array_of(point3_schema("Points along the line"), "Points along the line"),
            "color": color_schema("Solid color to use for the whole line. One of `color` or `colors` must be provided."),
            "colors": array_of(color_schema("Per-point colors"), "Per-point colors (if specified, must have the same length as `points`). One of `color` or `colors` must be provided."),
            "indices": indices()
        }),
    );
    let triangles = object_schema(
        "foxglove.TriangleListPrimitive",
        "A primitive representing a set of triangles or a surface tiled by triangles",
        json!({
            "pose": pose_schema("Origin of triangles relative to reference frame"),
            "points": array_of(point3_schema("Vertices"), "Vertices to use for triangles, interpreted as a list of triples (0-1-2, 3-4-5, ...)"),
            "color": color_schema("Solid color to use for the whole shape"),
            "colors": array_of(color_schema("Per-vertex colors"), "Per-vertex colors"),
            "indices": indices()
        }),
    );
    let text = object_schema(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        json!({
            "pose": pose_schema("Position of the center of the text box and orientation of the text"),
            "billboard": { "type": "boolean", "description": "Whether the text should respect `pose.orientation` (false) or always face the camera (true)" },
            "font_size": { "type": "number", "description": "Font size (height of one line of text)" },
            "scale_invariant": { "type": "boolean", "description": "Indicates whether `font_size` is a fixed size in screen pixels (true), or specified in world coordinates and scales with distance from the camera (false)" },
            "color": color_schema("Color of the text"),
            "text": { "type": "string", "description": "Text" }
        }),
    );
    let model = object_schema(
        "foxglove.ModelPrimitive",
        "A primitive representing a 3D model file loaded from an external URL or embedded data",
        json!({
            "pose": pose_schema("Origin of model relative to reference frame"),
            "scale": vector3_schema("Scale factor to apply to the model along each axis"),
            "color": color_schema("Solid color to use for the whole model if `override_color` is true."),
            "override_color": { "type": "boolean", "description": "Whether to use the color specified in `color` instead of any materials embedded in the original model." },
            "url": { "type": "string", "description": "URL pointing to model file. One of `url` or `data` should be provided." },
            "media_type": { "type": "string", "description": "[Media type](https://developer.mozilla.org/en-US/docs/Web/HTTP/Basics_of_HTTP/MIME_types) of embedded model (e.g. `model/gltf-binary`)." },
            "data": { "type": "string", "contentEncoding": "base64", "description": "Embedded model. One of `url` or `data` should be provided." }
        }),
    );
    object_schema(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the same frame of reference.",
        json!({
            "timestamp": time_schema("Timestamp of the entity"),
            "frame_id": { "type": "string", "description": "Frame of reference" },
            "id": { "type": "string", "description": "Identifier for the entity. A entity will replace any prior entity on the same topic with the same `id`." },
            "lifetime": duration_schema("Length of time (relative to `timestamp`) after which the entity should be automatically removed. Zero value indicates the entity should remain visible until it is replaced or deleted."),
            "frame_locked": { "type": "boolean", "description": "Whether the entity should keep its location in the fixed frame (false) or follow the frame specified in `frame_id` as it moves relative to the fixed frame (true)" },
            "metadata": array_of(object_schema("foxglove.KeyValuePair", "A key with its associated value", json!({
                "key": { "type": "string", "description": "Key" },
                "value": { "type": "string", "description": "Value" }
            })), "Additional user-provided metadata associated with the entity. Keys must be unique."),
            "arrows": array_of(arrow, "Arrow primitives"),
            "cubes": array_of(sized("foxglove.CubePrimitive", "A primitive representing a cube or rectangular prism"), "Cube primitives"),
            "spheres": array_of(sized("foxglove.SpherePrimitive", "A primitive representing a sphere or ellipsoid"), "Sphere primitives"),
            "cylinders": array_of(cylinder, "Cylinder primitives"),
            "lines": array_of(line, "Line primitives"),
            "triangles": array_of(triangles, "Triangle list primitives"),
            "texts": array_of(text, "Text primitives"),
            "models": array_of(model, "Model primitives")
        }),
    )
}

/// The JSON schema of `foxglove.SceneUpdate`.
pub fn scene_update_schema() -> Value {
    let deletion = object_schema(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        json!({
            "timestamp": time_schema("Timestamp of the deletion. Only matching entities earlier than this timestamp will be deleted."),
            "type": enum_schema("foxglove.SceneEntityDeletionType", "Type of deletion action to perform", &["MATCHING_ID", "ALL"]),
            "id": { "type": "string", "description": "Identifier which must match if `type` is `MATCHING_ID`." }
        }),
    );
    let mut schema = object_schema(
        SCENE_UPDATE_SCHEMA_NAME,
        "An update to the entities displayed in a 3D scene",
        json!({
            "deletions": array_of(deletion, "Scene entities to delete"),
            "entities": array_of(scene_entity_schema(), "Scene entities to add or replace")
        }),
    );
    schema["$comment"] = json!("Written from foxglove.SceneUpdate of Foxglove's schemas");
    schema
}

/// The JSON schema of `foxglove.FrameTransform`.
pub fn frame_transform_schema() -> Value {
    object_schema(
        FRAME_TRANSFORM_SCHEMA_NAME,
        "A transform between two reference frames in 3D space",
        json!({
            "timestamp": time_schema("Timestamp of transform"),
            "parent_frame_id": { "type": "string", "description": "Name of the parent frame" },
            "child_frame_id": { "type": "string", "description": "Name of the child frame" },
            "translation": vector3_schema("Translation component of the transform, representing the position of the child frame's origin in the parent frame."),
            "rotation": quaternion_schema("Rotation component of the transform, representing the orientation of the child frame in the parent frame")
        }),
    )
}

/// The JSON schema of `foxglove.PoseInFrame`.
pub fn pose_in_frame_schema() -> Value {
    object_schema(
        POSE_IN_FRAME_SCHEMA_NAME,
        "A timestamped pose for an object or reference frame in 3D space",
        json!({
            "timestamp": time_schema("Timestamp of pose"),
            "frame_id": { "type": "string", "description": "Frame of reference for pose position and orientation" },
            "pose": pose_schema("Pose in 3D space")
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_line_has_the_schema_fields() {
        let line = LogLine {
            timestamp: FoxgloveTime::from_ns(3_500_000_001),
            level: LogLevel::Error,
            message: "sonar died".into(),
            name: "sonar".into(),
            file: String::new(),
            line: 0,
        };
        let json = serde_json::to_value(&line).expect("json");
        assert_eq!(
            json["timestamp"],
            serde_json::json!({ "sec": 3, "nsec": 500_000_001 })
        );
        assert_eq!(json["level"], 4);
        let schema = log_schema();
        for key in json.as_object().expect("object").keys() {
            assert!(schema["properties"].get(key).is_some(), "{key}");
        }
    }

    /// Where `value` breaks `schema` (a key not in `properties`, a required key missing, a
    /// wrong JSON type), as a path; `None` when it conforms. `oneOf` of consts is an enum.
    pub(crate) fn violation(value: &Value, schema: &Value, path: &str) -> Option<String> {
        if let Some(options) = schema.get("oneOf").and_then(Value::as_array) {
            let ok = options.iter().any(|o| o.get("const") == Some(value));
            return (!ok).then(|| format!("{path}: {value} is none of the enum's values"));
        }
        let kind = schema.get("type").and_then(Value::as_str).unwrap_or("");
        let fits = match kind {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "number" => value.is_number(),
            "integer" => value.is_u64() || value.is_i64(),
            "string" => value.is_string(),
            "boolean" => value.is_boolean(),
            _ => true,
        };
        if !fits {
            return Some(format!("{path}: {value} is not of type {kind}"));
        }
        if let (Some(object), Some(properties)) = (value.as_object(), schema.get("properties")) {
            for key in schema["required"].as_array().into_iter().flatten() {
                let key = key.as_str().unwrap_or("");
                if !object.contains_key(key) {
                    return Some(format!("{path}.{key}: required but missing"));
                }
            }
            for (key, field) in object {
                let Some(sub) = properties.get(key) else {
                    return Some(format!("{path}.{key}: not in the schema"));
                };
                if let Some(v) = violation(field, sub, &format!("{path}.{key}")) {
                    return Some(v);
                }
            }
        }
        if let (Some(items), Some(schema)) = (value.as_array(), schema.get("items")) {
            for (i, item) in items.iter().enumerate() {
                if let Some(v) = violation(item, schema, &format!("{path}[{i}]")) {
                    return Some(v);
                }
            }
        }
        None
    }

    /// Checks that `value` conforms to `schema`, which is titled `name`.
    fn check(value: &impl Serialize, schema: &Value, name: &str) {
        assert_eq!(schema["title"], name);
        let json = serde_json::to_value(value).expect("json");
        assert_eq!(violation(&json, schema, "$"), None, "{name}: {json}");
    }

    #[test]
    fn every_message_conforms_to_its_schema() {
        let t = FoxgloveTime::from_ns(1_500_000_000);
        let pose = Pose::at(Vector3::from([1.0, 2.0, 3.0]));
        let color = Color {
            r: 1.0,
            g: 0.5,
            b: 0.0,
            a: 0.3,
        };
        let mut entity = SceneEntity::new(t, "ned", "vehicle");
        entity.metadata.push(KeyValuePair {
            key: "k".into(),
            value: "v".into(),
        });
        entity.arrows.push(ArrowPrimitive {
            pose,
            shaft_length: 1.0,
            shaft_diameter: 0.1,
            head_length: 0.2,
            head_diameter: 0.3,
            color,
        });
        entity.spheres.push(SpherePrimitive {
            pose,
            size: Vector3::from([2.0; 3]),
            color,
        });
        entity.lines.push(LinePrimitive {
            line_type: LineType::LineStrip,
            pose,
            thickness: 1.0,
            scale_invariant: false,
            points: vec![Vector3::default(); 2],
            color,
            colors: vec![],
            indices: vec![0, 1],
        });
        entity.texts.push(TextPrimitive {
            pose,
            billboard: true,
            font_size: 5.0,
            scale_invariant: false,
            color,
            text: "1".into(),
        });
        let update = SceneUpdate {
            deletions: vec![SceneEntityDeletion {
                timestamp: t,
                deletion_type: DeletionType::All,
                id: String::new(),
            }],
            entities: vec![entity],
        };
        check(&update, &scene_update_schema(), SCENE_UPDATE_SCHEMA_NAME);
        let transform = FrameTransform {
            timestamp: t,
            parent_frame_id: "world".into(),
            child_frame_id: "ned".into(),
            translation: Vector3::default(),
            rotation: Quaternion::IDENTITY,
        };
        check(
            &transform,
            &frame_transform_schema(),
            FRAME_TRANSFORM_SCHEMA_NAME,
        );
        let pose = PoseInFrame {
            timestamp: t,
            frame_id: "ned".into(),
            pose,
        };
        check(&pose, &pose_in_frame_schema(), POSE_IN_FRAME_SCHEMA_NAME);
        let line = LogLine {
            timestamp: t,
            level: LogLevel::Info,
            message: "m".into(),
            name: "n".into(),
            file: String::new(),
            line: 0,
        };
        check(&line, &log_schema(), LOG_SCHEMA_NAME);
        // The checker itself refuses what breaks a schema.
        let mut broken = serde_json::to_value(&transform).expect("json");
        broken["rotation"]["v"] = json!(1.0);
        assert!(violation(&broken, &frame_transform_schema(), "$").is_some());
        broken["rotation"]
            .as_object_mut()
            .expect("object")
            .remove("v");
        broken["rotation"]
            .as_object_mut()
            .expect("object")
            .remove("w");
        assert!(violation(&broken, &frame_transform_schema(), "$").is_some());
    }
}
