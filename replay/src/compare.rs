//! Comparing a replayed sample with the recorded one, field by field.

use crate::Divergence;
use serde_json::Value;

/// Compares the output of one cycle: the first recorded sample with the first replayed one
/// (a process publishes one output per cycle; a restart in the recording may have logged a
/// cycle twice). Both may be absent (an output dropped on purpose). Returns the number of
/// samples found equal (0 or 1), or where they differ.
pub fn compare_cycle(
    topic: &str,
    cycle: u64,
    recorded: &[Value],
    replayed: &[Value],
) -> Result<u64, Divergence> {
    let none = || "none".to_string();
    match (recorded.first(), replayed.first()) {
        (None, None) => Ok(0),
        (Some(r), Some(p)) => match first_difference(r, p) {
            None => Ok(1),
            Some(d) => Err(Divergence {
                topic: topic.to_string(),
                cycle,
                path: d.path,
                recorded: d.recorded.to_string(),
                replayed: d.replayed.to_string(),
            }),
        },
        (r, p) => Err(Divergence {
            topic: topic.to_string(),
            cycle,
            path: String::new(),
            recorded: r.map_or_else(none, |v| without_stamps(v).to_string()),
            replayed: p.map_or_else(none, |v| without_stamps(v).to_string()),
        }),
    }
}

/// The first place where two samples differ.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// The field path: `a.b[2].c`.
    pub path: String,
    pub recorded: Value,
    pub replayed: Value,
}

/// `sample` without its wall-clock stamp (`header.publish_ns`), the one field that differs
/// between two runs of the same inputs.
pub fn without_stamps(sample: &Value) -> Value {
    let mut sample = sample.clone();
    if let Some(header) = sample.get_mut("header").and_then(Value::as_object_mut) {
        header.remove("publish_ns");
    }
    sample
}

/// The first difference between `recorded` and `replayed` in field order (wall-clock stamps
/// aside), or `None` when they are equal. Numbers are equal only when they are the same
/// number: the log keeps every `f64` exactly.
pub fn first_difference(recorded: &Value, replayed: &Value) -> Option<Difference> {
    walk(
        &without_stamps(recorded),
        &without_stamps(replayed),
        String::new(),
    )
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn walk(a: &Value, b: &Value, path: String) -> Option<Difference> {
    let differ = |path: String| {
        Some(Difference {
            path,
            recorded: a.clone(),
            replayed: b.clone(),
        })
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (key, value) in x {
                match y.get(key) {
                    Some(other) => {
                        if let Some(d) = walk(value, other, join(&path, key)) {
                            return Some(d);
                        }
                    }
                    None => {
                        return Some(Difference {
                            path: join(&path, key),
                            recorded: value.clone(),
                            replayed: Value::Null,
                        })
                    }
                }
            }
            y.iter()
                .find(|(key, _)| !x.contains_key(*key))
                .map(|(key, value)| Difference {
                    path: join(&path, key),
                    recorded: Value::Null,
                    replayed: value.clone(),
                })
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                if let Some(d) = walk(p, q, format!("{path}[{i}]")) {
                    return Some(d);
                }
            }
            if x.len() != y.len() {
                return differ(format!("{path}.len()"));
            }
            None
        }
        (Value::Number(x), Value::Number(y)) => {
            // Integers compare as integers, anything else as the f64 it is.
            let same = match (x.as_u64(), y.as_u64(), x.as_i64(), y.as_i64()) {
                (Some(p), Some(q), _, _) => p == q,
                (_, _, Some(p), Some(q)) => p == q,
                _ => x.as_f64() == y.as_f64(),
            };
            if same {
                None
            } else {
                differ(path)
            }
        }
        _ if a == b => None,
        _ => differ(path),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The first difference of `recorded` and `replayed` is at `path` (`None`: they match).
    fn check(recorded: Value, replayed: Value, path: Option<&str>) {
        let got = first_difference(&recorded, &replayed);
        assert_eq!(
            got.as_ref().map(|d| d.path.as_str()),
            path,
            "{recorded} vs {replayed}: {got:?}"
        );
        if let Some(d) = got {
            // The values reported are the ones found at that path.
            assert_ne!(d.recorded, d.replayed);
        }
    }

    #[test]
    fn the_first_differing_field_is_named() {
        let header = |stamp: u64| json!({ "cycle": 3, "sim_time_s": 0.06, "publish_ns": stamp });
        check(
            json!({ "header": header(1), "x": 1.5 }),
            json!({ "header": header(2), "x": 1.5 }),
            None,
        );
        check(
            json!({ "header": header(1), "x": 1.5, "y": [0.0, 2.0] }),
            json!({ "header": header(1), "x": 1.5, "y": [0.0, 2.000000000000001] }),
            Some("y[1]"),
        );
        check(
            json!({ "header": header(1), "a": 1.0, "b": 2.0 }),
            json!({ "header": header(1), "a": 0.5, "b": 3.0 }),
            Some("a"),
        );
        check(
            json!({ "tracks": [{ "id": 1, "position_m": [1.0, 2.0, 3.0] }] }),
            json!({ "tracks": [{ "id": 1, "position_m": [1.0, 2.5, 3.0] }] }),
            Some("tracks[0].position_m[1]"),
        );
        check(
            json!({ "tracks": [{ "id": 1 }] }),
            json!({ "tracks": [{ "id": 1 }, { "id": 2 }] }),
            Some("tracks.len()"),
        );
        check(
            json!({ "header": { "cycle": 3 } }),
            json!({ "header": { "cycle": 4 } }),
            Some("header.cycle"),
        );
        check(json!({ "a": 1 }), json!({ "b": 1 }), Some("a"));
        check(json!({ "a": 1 }), json!({ "a": 1, "b": 1 }), Some("b"));
        check(json!({ "s": "x" }), json!({ "s": "y" }), Some("s"));
        // A non-finite number is logged as null and differs from any number.
        check(json!({ "v": null }), json!({ "v": 0.0 }), Some("v"));
        // Integers and floats of the same value are the same number.
        check(json!({ "v": 1 }), json!({ "v": 1.0 }), None);
    }

    #[test]
    fn a_cycle_compares_its_first_samples_and_notices_a_missing_one() {
        let a = json!({ "header": { "cycle": 7, "publish_ns": 1 }, "x": 1.0 });
        let b = json!({ "header": { "cycle": 7, "publish_ns": 2 }, "x": 2.0 });
        let same = json!({ "header": { "cycle": 7, "publish_ns": 3 }, "x": 1.0 });
        let topic = "auv/guidance";
        assert_eq!(compare_cycle(topic, 7, &[], &[]), Ok(0));
        assert_eq!(
            compare_cycle(topic, 7, &[a.clone(), b.clone()], &[same]),
            Ok(1)
        );
        let d = compare_cycle(topic, 7, std::slice::from_ref(&a), &[b]).expect_err("differs");
        assert_eq!(
            (
                d.cycle,
                d.path.as_str(),
                d.recorded.as_str(),
                d.replayed.as_str()
            ),
            (7, "x", "1.0", "2.0")
        );
        let d = compare_cycle(topic, 7, &[a], &[]).expect_err("missing");
        assert_eq!((d.path.as_str(), d.replayed.as_str()), ("", "none"));
        assert!(!d.recorded.contains("publish_ns"), "{}", d.recorded);
    }
}
