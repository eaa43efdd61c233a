//! The campaign file: [`CampaignFile`], read and validated once ([`CampaignFile::parse`]),
//! every error naming the file, the line and the key.
//!
//! ```toml
//! [campaign]
//! name = "encounters"
//! base = "../launch/encounter_base.toml"   # relative to this file
//! seed = 20261217
//! keep_logs = "failures"                   # "failures" (default), "all" or "none"
//!
//! # Named variants, each a set of launch-file keys (dotted paths) and their values.
//! [[variants]]
//! name = "default"
//! [[variants]]
//! name = "paper"
//! set = { "planner.extensions.profile" = "paper" }
//!
//! # Grids: every run is flown once per value of each axis (a cartesian product, crossed
//! # with the variants and the encounters).
//! [[grid]]
//! key = "sonar"
//! values = [{ model = "ideal", range_m = 300.0 }, { model = "realistic" }]
//! labels = ["ideal", "sonar"]
//!
//! [encounters]            # see EncounterSpec for every key and its default
//! count = 500
//! ```
//!
//! The runs are every encounter times every variant times every combination of the grids'
//! values, numbered in that order (the encounter varies slowest). With no `[encounters]`
//! table the base launch file's own obstacles are flown, once per variant and grid point.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

use auv_launch::{key_at, line_of, locate};

use crate::encounter::EncounterSpec;

/// Which run folders keep their MCAP log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KeepLogs {
    /// Only failing runs (the default).
    #[default]
    Failures,
    /// Every run.
    All,
    /// None.
    None,
}

/// The `[campaign]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSettings {
    /// The campaign's name: letters, digits, '-' and '_' (it names the runs' missions).
    pub name: String,
    /// The base launch file, relative to the campaign file.
    pub base: PathBuf,
    /// Seed of the encounter generator and of every run's sensor seed.
    #[serde(default)]
    pub seed: u64,
    /// Which runs keep their logs.
    #[serde(default)]
    pub keep_logs: KeepLogs,
}

/// One named variant: launch-file keys and their values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Its name in the report.
    pub name: String,
    /// Launch-file key paths (`section.key`) and their values.
    #[serde(default)]
    pub set: toml::Table,
}

/// One grid axis: a launch-file key and the values it takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The launch-file key path.
    pub key: String,
    /// The values, at least one.
    pub values: Vec<toml::Value>,
    /// Names of the values in the report (default: the values as TOML).
    #[serde(default)]
    pub labels: Vec<String>,
}

impl Axis {
    /// The label of value `i`.
    pub fn label(&self, i: usize) -> String {
        match self.labels.get(i) {
            Some(label) => label.clone(),
            None => self.values.get(i).map(value_label).unwrap_or_default(),
        }
    }
}

/// A TOML value as a short label.
fn value_label(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A campaign file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// The `[campaign]` table.
    pub campaign: CampaignSettings,
    /// The variants; none: one variant, `base`, with nothing changed.
    #[serde(default)]
    pub variants: Vec<Variant>,
    /// The grid axes.
    #[serde(default)]
    pub grid: Vec<Axis>,
    /// The encounter generator; none: the base launch file's own obstacles.
    #[serde(default)]
    pub encounters: Option<EncounterSpec>,
}

/// Why a campaign file was refused.
#[derive(Debug, Error)]
pub enum CampaignError {
    /// The file cannot be read.
    #[error("{}: cannot read: {reason}", file.display())]
    Unreadable {
        /// The file.
        file: PathBuf,
        /// Why.
        reason: String,
    },
    /// A value is wrong; `line` is 1-based.
    #[error("{}:{line}: {}{message}", file.display(), if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The line of the key, or of the error.
        line: usize,
        /// The key path.
        key: String,
        /// What is wrong.
        message: String,
    },
}

impl CampaignFile {
    /// Reads and validates `path`.
    pub fn load(path: &Path) -> Result<CampaignFile, CampaignError> {
        let text = std::fs::read_to_string(path).map_err(|e| CampaignError::Unreadable {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        CampaignFile::parse(path, &text)
    }

    /// Parses and validates the text of campaign file `path`.
    pub fn parse(path: &Path, text: &str) -> Result<CampaignFile, CampaignError> {
        let file: CampaignFile = toml::from_str(text).map_err(|e| {
            let (line, key) = match e.span() {
                Some(span) => (line_of(text, span.start), key_at(text, span.start)),
                None => (1, String::new()),
            };
            CampaignError::Invalid {
                file: path.to_path_buf(),
                line,
                key,
                message: e.message().lines().collect::<Vec<_>>().join(" "),
            }
        })?;
        file.validate()
            .map_err(|(key, message)| CampaignError::Invalid {
                file: path.to_path_buf(),
                line: locate(text, &key),
                key,
                message,
            })?;
        Ok(file)
    }

    fn validate(&self) -> Result<(), (String, String)> {
        let name = &self.campaign.name;
        if name.is_empty()
            || name.len() > 40
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err((
                "campaign.name".into(),
                "must be 1 to 40 letters, digits, '-' or '_'".into(),
            ));
        }
        let mut names: Vec<&str> = Vec::new();
        for (i, v) in self.variants.iter().enumerate() {
            if v.name.is_empty() || names.contains(&v.name.as_str()) {
                return Err((
                    format!("variants[{i}].name"),
                    format!("`{}` is empty or named twice", v.name),
                ));
            }
            names.push(&v.name);
        }
        for (i, axis) in self.grid.iter().enumerate() {
            if axis.key.trim().is_empty() {
                return Err((format!("grid[{i}].key"), "is empty".into()));
            }
            if axis.values.is_empty() {
                return Err((
                    format!("grid[{i}].values"),
                    "needs at least one value".into(),
                ));
            }
            if !axis.labels.is_empty() && axis.labels.len() != axis.values.len() {
                return Err((
                    format!("grid[{i}].labels"),
                    format!(
                        "has {} labels for {} values",
                        axis.labels.len(),
                        axis.values.len()
                    ),
                ));
            }
        }
        if let Some(e) = &self.encounters {
            e.validate()
                .map_err(|(k, m)| (format!("encounters.{k}"), m))?;
        }
        Ok(())
    }

    /// The variants flown: those named, or one called `base` changing nothing.
    pub fn variants(&self) -> Vec<Variant> {
        if self.variants.is_empty() {
            vec![Variant {
                name: "base".into(),
                set: toml::Table::new(),
            }]
        } else {
            self.variants.clone()
        }
    }

    /// Every combination of the grid's values, as (label, [(key, value)]), the last axis
    /// varying fastest; one empty combination without a grid.
    pub fn grid_points(&self) -> Vec<(String, Vec<(String, toml::Value)>)> {
        type Point = (Vec<String>, Vec<(String, toml::Value)>);
        let mut points: Vec<Point> = vec![(vec![], vec![])];
        for axis in &self.grid {
            let mut next = Vec::with_capacity(points.len() * axis.values.len());
            for (labels, sets) in &points {
                for (i, value) in axis.values.iter().enumerate() {
                    let mut labels = labels.clone();
                    labels.push(axis.label(i));
                    let mut sets = sets.clone();
                    sets.push((axis.key.clone(), value.clone()));
                    next.push((labels, sets));
                }
            }
            points = next;
        }
        points
            .into_iter()
            .map(|(labels, sets)| (labels.join("/"), sets))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "[campaign]\nname = \"test\"\nbase = \"base.toml\"\n";

    fn parse(text: &str) -> Result<CampaignFile, CampaignError> {
        CampaignFile::parse(Path::new("dir/camp.toml"), text)
    }

    #[test]
    fn minimal_file_and_defaults() {
        let file = parse(HEAD).unwrap();
        assert_eq!(file.campaign.name, "test");
        assert_eq!(file.campaign.base, PathBuf::from("base.toml"));
        assert_eq!(file.campaign.seed, 0);
        assert_eq!(file.campaign.keep_logs, KeepLogs::Failures);
        assert_eq!(file.encounters, None);
        let variants = file.variants();
        assert_eq!(variants.len(), 1);
        assert_eq!(variants[0].name, "base");
        assert!(variants[0].set.is_empty());
        assert_eq!(file.grid_points(), vec![(String::new(), vec![])]);

        for (keep, expected) in [
            ("all", KeepLogs::All),
            ("none", KeepLogs::None),
            ("failures", KeepLogs::Failures),
        ] {
            let text = format!("{HEAD}seed = 20261217\nkeep_logs = \"{keep}\"\n");
            let file = parse(&text).unwrap();
            assert_eq!(file.campaign.keep_logs, expected);
            assert_eq!(file.campaign.seed, 20261217);
        }

        // An empty [encounters] table is the generator's defaults; named variants are kept,
        // their quoted dotted keys one key each.
        let text = format!(
            "{HEAD}[[variants]]\nname = \"a\"\n[[variants]]\nname = \"b\"\n\
             set = {{ \"planner.extensions.profile\" = \"paper\", \"sonar.seed\" = 3 }}\n\
             [encounters]\n"
        );
        let file = parse(&text).unwrap();
        assert_eq!(file.encounters, Some(EncounterSpec::default()));
        let variants = file.variants();
        assert_eq!(
            variants.iter().map(|v| v.name.as_str()).collect::<Vec<_>>(),
            ["a", "b"]
        );
        assert!(variants[0].set.is_empty());
        assert_eq!(
            variants[1].set.get("planner.extensions.profile"),
            Some(&toml::Value::String("paper".into()))
        );
        assert_eq!(
            variants[1].set.get("sonar.seed"),
            Some(&toml::Value::Integer(3))
        );

        let file = parse(&format!(
            "{HEAD}[encounters]\ncount = 7\nclasses = [\"head_on\"]\n"
        ))
        .unwrap();
        let spec = file.encounters.unwrap();
        assert_eq!(spec.count, 7);
        assert_eq!(spec.classes, [crate::EncounterClass::HeadOn]);
        assert_eq!(spec.radius_m, EncounterSpec::default().radius_m);
    }

    /// `text` is refused with an error naming the file, `line` (when given) and `key`.
    fn check_refused(text: &str, line: Option<usize>, key: &str) {
        let err = match parse(text) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e,
        };
        let shown = err.to_string();
        assert!(shown.starts_with("dir/camp.toml:"), "{shown}");
        assert!(shown.contains(key), "`{shown}` does not name `{key}`");
        match (&err, line) {
            (CampaignError::Invalid { line: got, .. }, Some(line)) => {
                assert_eq!(*got, line, "{shown}");
                assert!(
                    shown.starts_with(&format!("dir/camp.toml:{line}: ")),
                    "{shown}"
                );
            }
            (CampaignError::Invalid { .. }, None) => {}
            (other, _) => panic!("not Invalid: {other:?}"),
        }
    }

    #[test]
    fn errors_name_file_line_and_key() {
        let grid = "[[grid]]\nkey = \"sonar\"\n";
        for (text, line, key) in [
            // Unknown keys, at their line.
            (format!("{HEAD}sedd = 3\n"), Some(4), "sedd"),
            (
                format!("{HEAD}[[variants]]\nname = \"a\"\nsett = {{}}\n"),
                Some(6),
                "sett",
            ),
            (
                format!("{HEAD}{grid}values = [1]\nlabel = [\"x\"]\n"),
                Some(7),
                "label",
            ),
            (
                format!("{HEAD}\n[encounters]\ncount = 3\ncout = 5\n"),
                Some(7),
                "cout",
            ),
            (format!("{HEAD}[extra]\nx = 1\n"), Some(4), "extra"),
            // Wrong types and missing keys.
            (
                format!("{HEAD}seed = \"one\"\n"),
                Some(4),
                "campaign.seed: invalid type: string \"one\", expected u64",
            ),
            (format!("{HEAD}keep_logs = \"some\"\n"), Some(4), "some"),
            ("[campaign]\nname = \"x\"\n".to_string(), None, "base"),
            (
                format!("{HEAD}[encounters]\nclasses = [\"sideways\"]\n"),
                Some(5),
                "sideways",
            ),
            // Bad values, named by key.
            (
                "[campaign]\nbase = \"b.toml\"\nname = \"two words\"\n".to_string(),
                Some(3),
                "campaign.name",
            ),
            (
                "[campaign]\nname = \"\"\nbase = \"b.toml\"\n".to_string(),
                Some(2),
                "campaign.name",
            ),
            (
                format!("{HEAD}[[variants]]\nname = \"\"\n"),
                Some(5),
                "variants[0].name",
            ),
            (
                format!("{HEAD}[[variants]]\nname = \"a\"\n[[variants]]\nname = \"a\"\n"),
                Some(7),
                "variants[1].name",
            ),
            (
                "[[variants]]\nname = \"a\"\n[campaign]\nname = \"bad name\"\nbase = \"b\"\n"
                    .to_string(),
                Some(4),
                "campaign.name",
            ),
            (
                format!("{HEAD}[[grid]]\nkey = \"a\"\nvalues = [1]\n[[grid]]\nkey = \"b\"\nvalues = []\n"),
                Some(9),
                "grid[1].values",
            ),
            (
                format!("{HEAD}\n{grid}values = []\n"),
                Some(7),
                "grid[0].values",
            ),
            (
                format!("{HEAD}[[grid]]\nkey = \" \"\nvalues = [1]\n"),
                Some(5),
                "grid[0].key",
            ),
            (
                format!("{HEAD}{grid}values = [1, 2]\nlabels = [\"one\"]\n"),
                Some(7),
                "grid[0].labels",
            ),
            (
                format!("{HEAD}\n[encounters]\ncount = 0\n"),
                Some(6),
                "encounters.count",
            ),
            (
                format!("{HEAD}[encounters]\ncount = 5\nmeeting_time_s = [10.0, 5.0]\n"),
                Some(6),
                "encounters.meeting_time_s",
            ),
            (
                format!("{HEAD}[encounters]\nmultiple_count = [0, 2]\n"),
                Some(5),
                "encounters.multiple_count",
            ),
            (
                format!(
                    "{HEAD}[encounters]\ncount = 2\n[[encounters.tracks]]\nname = \"t\"\n\
                     waypoints_m = [[0.0, 0.0, 0.0]]\n"
                ),
                Some(8),
                "encounters.tracks[0].waypoints_m",
            ),
        ] {
            check_refused(&text, line, key);
        }
    }

    #[test]
    fn grid_points_cross_the_axes() {
        let text = format!(
            "{HEAD}[[grid]]\nkey = \"planner.avoidance_radius_m\"\nvalues = [100.0, 150.0]\n\
             labels = [\"near\", \"far\"]\n\
             [[grid]]\nkey = \"sonar.model\"\nvalues = [\"ideal\", 2, {{ a = 1 }}]\n"
        );
        let file = parse(&text).unwrap();
        let points = file.grid_points();
        let labels: Vec<&str> = points.iter().map(|(l, _)| l.as_str()).collect();
        assert_eq!(
            labels,
            [
                "near/ideal",
                "near/2",
                "near/{ a = 1 }",
                "far/ideal",
                "far/2",
                "far/{ a = 1 }"
            ]
        );
        let radius = |x: f64| {
            (
                "planner.avoidance_radius_m".to_string(),
                toml::Value::Float(x),
            )
        };
        let model = |v: toml::Value| ("sonar.model".to_string(), v);
        let table: toml::Value = toml::Value::Table(toml::toml! { a = 1 });
        assert_eq!(
            points[0].1,
            [radius(100.0), model(toml::Value::String("ideal".into()))]
        );
        assert_eq!(points[1].1, [radius(100.0), model(toml::Value::Integer(2))]);
        assert_eq!(points[5].1, [radius(150.0), model(table)]);
        // The variants are untouched by a grid.
        assert_eq!(file.variants()[0].name, "base");

        let axis = &file.grid[1];
        assert_eq!(
            (axis.label(0), axis.label(1), axis.label(3)),
            ("ideal".to_string(), "2".to_string(), String::new())
        );
        assert_eq!(file.grid[0].label(1), "far");
        let booleans = Axis {
            key: "k".into(),
            values: vec![toml::Value::Boolean(true), toml::Value::Float(0.5)],
            labels: vec![],
        };
        assert_eq!(
            (booleans.label(0), booleans.label(1)),
            ("true".into(), "0.5".into())
        );
    }
}
