//! How the fields of samples are logged as JSON: clock stamps as decimal strings
//! ([`StampText`]), "no limit" as `null` (the samples' arrays are the `logged` module's).

use schemars::JsonSchema;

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
