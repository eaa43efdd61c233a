//! Foxglove's geometry types: [`Vector3`], [`Point3`], [`Quaternion`], [`Pose`], [`Color`],
//! and [`KeyValuePair`] for metadata. Doc comments are the schemas' descriptions.

use schemars::JsonSchema;
use serde::Serialize;

/// A vector in 3D space that represents a direction only
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Vector3")]
pub struct Vector3 {
    /// x component
    pub x: f64,
    /// y component
    pub y: f64,
    /// z component
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

/// A point representing a position in 3D space
// The fields of `Vector3`, under Foxglove's other name.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Point3")]
pub struct Point3 {
    /// x component
    pub x: f64,
    /// y component
    pub y: f64,
    /// z component
    pub z: f64,
}

impl From<[f64; 3]> for Point3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Point3 { x, y, z }
    }
}

/// A quaternion representing a rotation in 3D space
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Quaternion")]
pub struct Quaternion {
    /// x component
    pub x: f64,
    /// y component
    pub y: f64,
    /// z component
    pub z: f64,
    /// w component
    pub w: f64,
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

/// A position and orientation for an object or reference frame in 3D space
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Pose")]
pub struct Pose {
    /// Point denoting position in 3D space
    pub position: Vector3,
    /// Quaternion denoting orientation in 3D space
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

/// A color in RGBA format
// Components in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.Color")]
pub struct Color {
    /// r component
    pub r: f64,
    /// g component
    pub g: f64,
    /// b component
    pub b: f64,
    /// a component
    pub a: f64,
}

/// A key with its associated value
#[derive(Debug, Clone, PartialEq, Eq, Serialize, JsonSchema)]
#[schemars(title = "foxglove.KeyValuePair")]
pub struct KeyValuePair {
    /// Key
    pub key: String,
    /// Value
    pub value: String,
}
