use super::*;
use serde_json::json;

/// Where `value` breaks `schema` (a key not in `properties`, a required key missing, a wrong
/// JSON type, a number out of `minimum`..`maximum`), as a path; `None` when it conforms.
/// `oneOf` of consts is an enum.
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
    if let Some(n) = value.as_f64() {
        let bound = |key: &str| schema.get(key).and_then(Value::as_f64);
        if bound("minimum").is_some_and(|min| n < min)
            || bound("maximum").is_some_and(|max| n > max)
        {
            return Some(format!("{path}: {value} is out of range"));
        }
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

const T: FoxgloveTime = FoxgloveTime {
    sec: 1,
    nsec: 999_999_999,
};
const COLOR: Color = Color {
    r: 1.0,
    g: 0.5,
    b: 0.0,
    a: 0.3,
};

fn pose() -> Pose {
    Pose::at(Vector3::from([1.0, 2.0, 3.0]))
}

/// An entity with a primitive of every kind, the ones the scene leaves empty too.
fn entity() -> SceneEntity {
    let mut entity = SceneEntity::new(T, "ned", "vehicle");
    entity.lifetime = FoxgloveDuration { sec: -1, nsec: 5 };
    entity.metadata.push(KeyValuePair {
        key: "k".into(),
        value: "v".into(),
    });
    entity.arrows.push(ArrowPrimitive {
        pose: pose(),
        shaft_length: 1.0,
        shaft_diameter: 0.1,
        head_length: 0.2,
        head_diameter: 0.3,
        color: COLOR,
    });
    let size = Vector3::from([2.0; 3]);
    entity.cubes.push(CubePrimitive {
        pose: pose(),
        size,
        color: COLOR,
    });
    entity.spheres.push(SpherePrimitive {
        pose: pose(),
        size,
        color: COLOR,
    });
    entity.cylinders.push(CylinderPrimitive {
        pose: pose(),
        size,
        bottom_scale: 1.0,
        top_scale: 0.5,
        color: COLOR,
    });
    for line_type in [LineType::LineStrip, LineType::LineLoop, LineType::LineList] {
        entity.lines.push(LinePrimitive {
            line_type,
            pose: pose(),
            thickness: 1.0,
            scale_invariant: false,
            points: vec![Point3::default(), Point3::from([1.0, 0.0, 0.0])],
            color: COLOR,
            colors: vec![COLOR; 2],
            indices: vec![0, 1],
        });
    }
    entity.triangles.push(TriangleListPrimitive {
        pose: pose(),
        points: vec![Point3::default(); 3],
        color: COLOR,
        colors: vec![],
        indices: vec![],
    });
    entity.texts.push(TextPrimitive {
        pose: pose(),
        billboard: true,
        font_size: 5.0,
        scale_invariant: false,
        color: COLOR,
        text: "1".into(),
    });
    entity.models.push(ModelPrimitive {
        pose: pose(),
        scale: Vector3::from([1.0; 3]),
        color: COLOR,
        override_color: false,
        url: String::new(),
        media_type: "model/gltf-binary".into(),
        data: "AAEC".into(),
    });
    entity
}

fn update() -> Value {
    let deletion = |deletion_type| SceneEntityDeletion {
        timestamp: T,
        deletion_type,
        id: "a".into(),
    };
    let update = SceneUpdate {
        deletions: vec![
            deletion(DeletionType::MatchingId),
            deletion(DeletionType::All),
        ],
        entities: vec![entity()],
    };
    serde_json::to_value(update).expect("json")
}

fn transform() -> Value {
    serde_json::to_value(FrameTransform {
        timestamp: T,
        parent_frame_id: "world".into(),
        child_frame_id: "ned".into(),
        translation: Vector3::default(),
        rotation: Quaternion::IDENTITY,
    })
    .expect("json")
}

fn pose_in_frame() -> Value {
    serde_json::to_value(PoseInFrame {
        timestamp: T,
        frame_id: "ned".into(),
        pose: pose(),
    })
    .expect("json")
}

fn log_line(level: LogLevel) -> LogLine {
    LogLine {
        timestamp: FoxgloveTime::from_ns(3_500_000_001),
        level,
        message: "sonar died".into(),
        name: "sonar".into(),
        file: String::new(),
        line: 0,
    }
}

fn json(value: impl Serialize) -> Value {
    serde_json::to_value(value).expect("json")
}

/// `value` changed at `path` (keys and indices) by `change`.
fn changed(mut value: Value, path: &[&str], change: impl FnOnce(&mut Value)) -> Value {
    let mut at = &mut value;
    for key in path {
        at = match key.parse::<usize>() {
            Ok(i) => &mut at[i],
            Err(_) => &mut at[*key],
        };
    }
    change(at);
    value
}

fn removed(value: Value, path: &[&str], key: &'static str) -> Value {
    changed(value, path, |v| {
        v.as_object_mut().expect("object").remove(key);
    })
}

/// Checks what [`violation`] finds in `value` against `schema`: `None`, or the start of its
/// message.
fn check(case: &str, value: &Value, schema: &Value, expected: Option<&str>) {
    let found = violation(value, schema, "$");
    match (expected, &found) {
        (None, None) => {}
        (Some(start), Some(found)) if found.starts_with(start) => {}
        _ => panic!("{case}: expected {expected:?}, found {found:?} in {value}"),
    }
}

#[test]
fn messages_conform_to_their_derived_schemas_and_broken_ones_do_not() {
    let (update_schema, transform_schema) = (scene_update_schema(), frame_transform_schema());
    let (pose_schema, log) = (pose_in_frame_schema(), log_schema());
    let entity = ["entities", "0"];
    let cases: Vec<(&str, Value, &Value, Option<&str>)> = vec![
        ("scene update", update(), &update_schema, None),
        ("frame transform", transform(), &transform_schema, None),
        ("pose in frame", pose_in_frame(), &pose_schema, None),
        ("info", json(log_line(LogLevel::Info)), &log, None),
        ("fatal", json(log_line(LogLevel::Fatal)), &log, None),
        ("unknown", json(log_line(LogLevel::Unknown)), &log, None),
        (
            "no w",
            removed(transform(), &["rotation"], "w"),
            &transform_schema,
            Some("$.rotation.w: required"),
        ),
        (
            "extra v",
            changed(transform(), &["rotation", "v"], |v| *v = json!(1.0)),
            &transform_schema,
            Some("$.rotation.v: not in"),
        ),
        (
            "no models",
            removed(update(), &entity, "models"),
            &update_schema,
            Some("$.entities[0].models: required"),
        ),
        (
            "no sec",
            removed(pose_in_frame(), &["timestamp"], "sec"),
            &pose_schema,
            Some("$.timestamp.sec: required"),
        ),
        (
            "nsec of a second",
            changed(pose_in_frame(), &["timestamp", "nsec"], |v| {
                *v = json!(1_000_000_000)
            }),
            &pose_schema,
            Some("$.timestamp.nsec: 1000000000 is out of range"),
        ),
        (
            "negative thickness",
            changed(
                update(),
                &["entities", "0", "lines", "0", "thickness"],
                |v| *v = json!(-1.0),
            ),
            &update_schema,
            Some("$.entities[0].lines[0].thickness: -1.0 is out"),
        ),
        (
            "line type 3",
            changed(update(), &["entities", "0", "lines", "2", "type"], |v| {
                *v = json!(3)
            }),
            &update_schema,
            Some("$.entities[0].lines[2].type: 3 is none"),
        ),
        (
            "deletion type 2",
            changed(update(), &["deletions", "1", "type"], |v| *v = json!(2)),
            &update_schema,
            Some("$.deletions[1].type: 2 is none"),
        ),
        (
            "level 6",
            changed(json(log_line(LogLevel::Info)), &["level"], |v| {
                *v = json!(6)
            }),
            &log,
            Some("$.level: 6 is none"),
        ),
        (
            "model data not a string",
            changed(update(), &["entities", "0", "models", "0", "data"], |v| {
                *v = json!([0, 1, 2])
            }),
            &update_schema,
            Some("$.entities[0].models[0].data: [0,1,2] is not of type string"),
        ),
        (
            "no line",
            removed(json(log_line(LogLevel::Error)), &[], "line"),
            &log,
            Some("$.line: required"),
        ),
    ];
    for (case, value, schema, expected) in &cases {
        check(case, value, schema, *expected);
    }
}

#[test]
fn messages_are_written_as_before() {
    let line = serde_json::to_string(&log_line(LogLevel::Error)).expect("json");
    let want = r#"{"timestamp":{"sec":3,"nsec":500000001},"level":4,"message":"sonar died","name":"sonar","file":"","line":0}"#;
    assert_eq!(line, want);
    // In field order, as the sink writes them (not through a `Value`, which sorts keys).
    let text = serde_json::to_string(&SceneEntity::new(T, "ned", "v")).expect("json");
    let want = r#"{"timestamp":{"sec":1,"nsec":999999999},"frame_id":"ned","id":"v","lifetime":{"sec":0,"nsec":0},"frame_locked":false,"metadata":[],"arrows":[],"cubes":[],"spheres":[],"cylinders":[],"lines":[],"triangles":[],"texts":[],"models":[]}"#;
    assert_eq!(text, want);
    let mut entity = SceneEntity::new(T, "ned", "v");
    entity.lines.push(LinePrimitive {
        line_type: LineType::LineList,
        pose: Pose::at(Vector3::from([1.0, 2.0, 3.0])),
        thickness: 0.5,
        scale_invariant: true,
        points: vec![Point3::from([1.0, 0.0, -2.5])],
        color: COLOR,
        colors: vec![],
        indices: vec![7],
    });
    let text = serde_json::to_string(&entity.lines).expect("json");
    let want = r#"[{"type":2,"pose":{"position":{"x":1.0,"y":2.0,"z":3.0},"orientation":{"x":0.0,"y":0.0,"z":0.0,"w":1.0}},"thickness":0.5,"scale_invariant":true,"points":[{"x":1.0,"y":0.0,"z":-2.5}],"color":{"r":1.0,"g":0.5,"b":0.0,"a":0.3},"colors":[],"indices":[7]}]"#;
    assert_eq!(text, want);
}

/// Foxglove's types by title, as each of the schemas must hold them wherever they appear: an
/// object's fields (every one required), or an enum's values.
const FOXGLOVE_TYPES: [(&str, &[&str]); 25] = [
    (
        LOG_SCHEMA_NAME,
        &["file", "level", "line", "message", "name", "timestamp"],
    ),
    (SCENE_UPDATE_SCHEMA_NAME, &["deletions", "entities"]),
    (
        FRAME_TRANSFORM_SCHEMA_NAME,
        &[
            "child_frame_id",
            "parent_frame_id",
            "rotation",
            "timestamp",
            "translation",
        ],
    ),
    (
        POSE_IN_FRAME_SCHEMA_NAME,
        &["frame_id", "pose", "timestamp"],
    ),
    ("time", &["nsec", "sec"]),
    ("duration", &["nsec", "sec"]),
    (
        "foxglove.LogLevel",
        &[
            "UNKNOWN=0",
            "DEBUG=1",
            "INFO=2",
            "WARNING=3",
            "ERROR=4",
            "FATAL=5",
        ],
    ),
    ("foxglove.Vector3", &["x", "y", "z"]),
    ("foxglove.Point3", &["x", "y", "z"]),
    ("foxglove.Quaternion", &["w", "x", "y", "z"]),
    ("foxglove.Pose", &["orientation", "position"]),
    ("foxglove.Color", &["a", "b", "g", "r"]),
    ("foxglove.KeyValuePair", &["key", "value"]),
    (
        "foxglove.ArrowPrimitive",
        &[
            "color",
            "head_diameter",
            "head_length",
            "pose",
            "shaft_diameter",
            "shaft_length",
        ],
    ),
    ("foxglove.CubePrimitive", &["color", "pose", "size"]),
    ("foxglove.SpherePrimitive", &["color", "pose", "size"]),
    (
        "foxglove.CylinderPrimitive",
        &["bottom_scale", "color", "pose", "size", "top_scale"],
    ),
    (
        "foxglove.LineType",
        &["LINE_STRIP=0", "LINE_LOOP=1", "LINE_LIST=2"],
    ),
    (
        "foxglove.LinePrimitive",
        &[
            "color",
            "colors",
            "indices",
            "points",
            "pose",
            "scale_invariant",
            "thickness",
            "type",
        ],
    ),
    (
        "foxglove.TriangleListPrimitive",
        &["color", "colors", "indices", "points", "pose"],
    ),
    (
        "foxglove.TextPrimitive",
        &[
            "billboard",
            "color",
            "font_size",
            "pose",
            "scale_invariant",
            "text",
        ],
    ),
    (
        "foxglove.ModelPrimitive",
        &[
            "color",
            "data",
            "media_type",
            "override_color",
            "pose",
            "scale",
            "url",
        ],
    ),
    (
        "foxglove.SceneEntity",
        &[
            "arrows",
            "cubes",
            "cylinders",
            "frame_id",
            "frame_locked",
            "id",
            "lifetime",
            "lines",
            "metadata",
            "models",
            "spheres",
            "texts",
            "timestamp",
            "triangles",
        ],
    ),
    (
        "foxglove.SceneEntityDeletionType",
        &["MATCHING_ID=0", "ALL=1"],
    ),
    ("foxglove.SceneEntityDeletion", &["id", "timestamp", "type"]),
];

/// Every titled type in `schema` and its nested schemas, with what [`FOXGLOVE_TYPES`] lists of
/// it: an enum's `NAME=value`s, an object's required fields (sorted), or, when an object's
/// properties are not all required, the properties as `?name`.
fn titled_types(schema: &Value, found: &mut Vec<(String, Vec<String>)>) {
    let text = |v: &Value| v.as_str().unwrap_or_default().to_owned();
    if let Some(title) = schema.get("title").and_then(Value::as_str) {
        let names = if let Some(options) = schema.get("oneOf").and_then(Value::as_array) {
            let value = |o: &Value| format!("{}={}", text(&o["title"]), o["const"]);
            options.iter().map(value).collect()
        } else {
            let required: Vec<String> = schema["required"]
                .as_array()
                .map(|r| r.iter().map(text).collect())
                .unwrap_or_default();
            let properties = schema["properties"].as_object().into_iter().flatten();
            let mut names: Vec<String> = properties
                .map(|(k, _)| match required.contains(k) {
                    true => k.clone(),
                    false => format!("?{k}"),
                })
                .collect();
            names.sort_unstable();
            names
        };
        found.push((title.to_owned(), names));
    }
    for (_, property) in schema["properties"].as_object().into_iter().flatten() {
        titled_types(property, found);
    }
    if let Some(items) = schema.get("items") {
        titled_types(items, found);
    }
}

#[test]
fn the_derived_schemas_keep_foxglove_titles_and_require_every_field() {
    let roots = [
        (LOG_SCHEMA_NAME, log_schema()),
        (SCENE_UPDATE_SCHEMA_NAME, scene_update_schema()),
        (FRAME_TRANSFORM_SCHEMA_NAME, frame_transform_schema()),
        (POSE_IN_FRAME_SCHEMA_NAME, pose_in_frame_schema()),
    ];
    let mut found = Vec::new();
    for (name, schema) in &roots {
        assert_eq!(schema["title"], *name);
        // Foxglove reads nested types in place: no `$ref`s, no definitions.
        assert!(schema.get("definitions").is_none(), "{name}");
        titled_types(schema, &mut found);
    }
    for (title, names) in &found {
        let want = FOXGLOVE_TYPES.iter().find(|(t, _)| t == title);
        let want = want.unwrap_or_else(|| panic!("{title} is not a Foxglove type"));
        assert_eq!(names, want.1, "{title}");
    }
    for (title, _) in FOXGLOVE_TYPES {
        assert!(found.iter().any(|(t, _)| t == title), "{title} missing");
    }
}
