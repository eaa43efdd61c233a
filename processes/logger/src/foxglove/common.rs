//! What Foxglove's messages share: its time and duration, and its enums (written as integers,
//! their schema naming each value), defined by [`foxglove_enum`].

use schemars::schema::{Metadata, Schema, SchemaObject, SubschemaValidation};
use schemars::JsonSchema;
use serde::Serialize;

/// A time as Foxglove writes it (each use describes it in its own words).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[schemars(title = "time")]
pub struct FoxgloveTime {
    pub sec: u32,
    #[schemars(range(max = 999_999_999))]
    pub nsec: u32,
}

impl FoxgloveTime {
    /// `ns` since the epoch; beyond `u32::MAX` seconds, `u32::MAX` seconds.
    pub fn from_ns(ns: u64) -> FoxgloveTime {
        FoxgloveTime {
            sec: (ns / 1_000_000_000).min(u64::from(u32::MAX)) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// A length of time as Foxglove writes it (each use describes it in its own words).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, JsonSchema)]
#[schemars(title = "duration")]
pub struct FoxgloveDuration {
    pub sec: i32,
    #[schemars(range(max = 999_999_999))]
    pub nsec: u32,
}

/// The schema of a Foxglove enum titled `title`: one of the integer `values`, each titled with
/// its name.
pub(crate) fn enum_schema(title: &str, values: &[(&str, u8)]) -> Schema {
    let titled = |title: &str| {
        Some(Box::new(Metadata {
            title: Some(title.to_owned()),
            ..Metadata::default()
        }))
    };
    let one_of = values
        .iter()
        .map(|&(name, value)| {
            Schema::Object(SchemaObject {
                metadata: titled(name),
                const_value: Some(value.into()),
                ..SchemaObject::default()
            })
        })
        .collect();
    Schema::Object(SchemaObject {
        metadata: titled(title),
        subschemas: Some(Box::new(SubschemaValidation {
            one_of: Some(one_of),
            ..SubschemaValidation::default()
        })),
        ..SchemaObject::default()
    })
}

/// Defines a Foxglove enum: written as its integer value, its schema ([`enum_schema`]) made
/// from the same list of variants, so neither can gain a value the other lacks.
macro_rules! foxglove_enum {
    ($(#[$meta:meta])* $name:ident = $title:literal {
        $($variant:ident = $value:literal => $label:literal,)+
    }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $name {
            $($variant = $value,)+
        }

        impl ::serde::Serialize for $name {
            fn serialize<S: ::serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_u8(*self as u8)
            }
        }

        impl ::schemars::JsonSchema for $name {
            fn schema_name() -> String {
                $title.into()
            }

            fn is_referenceable() -> bool {
                false
            }

            fn json_schema(_: &mut ::schemars::gen::SchemaGenerator) -> ::schemars::schema::Schema {
                $crate::foxglove::common::enum_schema($title, &[$(($label, $value)),+])
            }
        }
    };
}
pub(crate) use foxglove_enum;
