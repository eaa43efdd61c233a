//! How samples are logged as JSON: clock stamps as decimal strings ([`StampText`]), "no limit"
//! as `null`, arrays as their valid entries only (and read back into fixed arrays).

use crate::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How a clock stamp (ns of CLOCK_MONOTONIC) is logged: a decimal string. The stamps pass
/// 2^53 after 104 days of a machine's uptime, beyond what a JSON reader that holds numbers as
/// doubles (JavaScript's, Foxglove's among them) keeps exactly, so they are written as the
/// protobuf JSON mapping writes 64-bit integers. Read back from a string or, as logs written
/// before hold them, a number.
pub struct StampText;

impl JsonSchema for StampText {
    fn schema_name() -> String {
        "StampText".into()
    }

    fn is_referenceable() -> bool {
        false
    }

    fn json_schema(_: &mut schemars::gen::SchemaGenerator) -> schemars::schema::Schema {
        use schemars::schema::{InstanceType, SchemaObject, StringValidation};
        SchemaObject {
            instance_type: Some(InstanceType::String.into()),
            string: Some(Box::new(StringValidation {
                // At most u64::MAX: 20 digits.
                pattern: Some("^[0-9]{1,20}$".into()),
                ..StringValidation::default()
            })),
            ..SchemaObject::default()
        }
        .into()
    }
}

/// A clock stamp as a decimal string ([`StampText`]), read back from a string or a number.
pub(crate) mod stamp_as_text {
    pub fn serialize<S: serde::Serializer>(value: &u64, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(value)
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<u64, D::Error> {
        struct Stamp;
        impl serde::de::Visitor<'_> for Stamp {
            type Value = u64;

            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a clock stamp in ns: a decimal string or an unsigned integer")
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<u64, E> {
                Ok(v)
            }

            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<u64, E> {
                v.parse().map_err(E::custom)
            }
        }
        deserializer.deserialize_any(Stamp)
    }
}

/// `u64::MAX` (no limit) as JSON `null`, every other value as itself.
pub(crate) mod no_limit_as_null {
    pub fn serialize<S: serde::Serializer>(value: &u64, serializer: S) -> Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&(*value != u64::MAX).then_some(*value), serializer)
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<u64, D::Error> {
        let value: Option<u64> = serde::Deserialize::deserialize(deserializer)?;
        Ok(value.unwrap_or(u64::MAX))
    }
}

/// Serialises the valid entries only, so a log holds what the sample means, not the padding.
impl Serialize for ObstacleTruth {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("ObstacleTruth", 3)?;
        s.serialize_field("header", &self.header)?;
        s.serialize_field("count", &self.count)?;
        s.serialize_field("obstacles", self.active())?;
        s.end()
    }
}

/// Serialises the valid entries only.
impl Serialize for ObstacleTracks {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("ObstacleTracks", 3)?;
        s.serialize_field("header", &self.header)?;
        s.serialize_field("count", &self.count)?;
        s.serialize_field("tracks", self.active())?;
        s.end()
    }
}

/// Serialises the text as a string.
impl Serialize for SupervisorEvent {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("SupervisorEvent", 5)?;
        s.serialize_field("header", &self.header)?;
        s.serialize_field("kind", &self.kind)?;
        s.serialize_field("process", &self.process)?;
        s.serialize_field("value", &self.value)?;
        s.serialize_field("text", &self.text())?;
        s.end()
    }
}

/// Reads what [`Serialize`] wrote for [`ObstacleTruth`]: the valid entries only.
impl<'de> Deserialize<'de> for ObstacleTruth {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Logged {
            header: Header,
            count: u32,
            obstacles: Vec<Obstacle>,
        }
        let logged = Logged::deserialize(deserializer)?;
        let mut truth = ObstacleTruth {
            header: logged.header,
            count: logged.count,
            ..ObstacleTruth::default()
        };
        fill_front(&mut truth.obstacles, &logged.obstacles, logged.count)?;
        Ok(truth)
    }
}

/// Reads what [`Serialize`] wrote for [`ObstacleTracks`]: the valid entries only.
impl<'de> Deserialize<'de> for ObstacleTracks {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Logged {
            header: Header,
            count: u32,
            tracks: Vec<Track>,
        }
        let logged = Logged::deserialize(deserializer)?;
        let mut tracks = ObstacleTracks {
            header: logged.header,
            count: logged.count,
            ..ObstacleTracks::default()
        };
        fill_front(&mut tracks.tracks, &logged.tracks, logged.count)?;
        Ok(tracks)
    }
}

/// Copies the logged entries to the front of a fixed array; refuses more than it holds or a
/// count that disagrees with the entries.
fn fill_front<T: Copy, E: serde::de::Error>(
    array: &mut [T; MAX_OBSTACLES],
    entries: &[T],
    count: u32,
) -> Result<(), E> {
    if entries.len() > MAX_OBSTACLES {
        return Err(E::invalid_length(
            entries.len(),
            &"at most MAX_OBSTACLES entries",
        ));
    }
    if entries.len() != count.min(MAX_OBSTACLES as u32) as usize {
        return Err(E::custom(format!(
            "count {count} but {} entries",
            entries.len()
        )));
    }
    array[..entries.len()].copy_from_slice(entries);
    Ok(())
}

/// Reads what [`Serialize`] wrote for [`SupervisorEvent`]: the text as a string.
impl<'de> Deserialize<'de> for SupervisorEvent {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Logged {
            header: Header,
            kind: u32,
            process: u32,
            value: f64,
            text: String,
        }
        let logged = Logged::deserialize(deserializer)?;
        if logged.text.len() > EVENT_TEXT_LEN {
            return Err(serde::de::Error::invalid_length(
                logged.text.len(),
                &"at most EVENT_TEXT_LEN bytes",
            ));
        }
        let mut event = SupervisorEvent {
            header: logged.header,
            kind: logged.kind,
            process: logged.process,
            value: logged.value,
            ..SupervisorEvent::default()
        };
        event.text[..logged.text.len()].copy_from_slice(logged.text.as_bytes());
        Ok(event)
    }
}
