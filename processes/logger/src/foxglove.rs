//! Foxglove's well-known `foxglove.Log` message, so a person sees the run's events as log lines
//! in Foxglove's Log panel and in any MCAP tool.

use serde::Serialize;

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
}
