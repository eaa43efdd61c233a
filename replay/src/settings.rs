//! `--set key.path=value`: one setting of a launch file changed for a replay.

use crate::ReplayError;

/// The launch file `text` with each of `settings` (`section.key=value`, the value in TOML
/// syntax; a bare word is a string) applied in order. A key path must name a table's key that
/// exists or a new key in an existing table; the launch file's own validation then judges the
/// result.
pub fn apply_settings(text: &str, settings: &[String]) -> Result<String, ReplayError> {
    if settings.is_empty() {
        return Ok(text.to_string());
    }
    let mut table: toml::Table = toml::from_str(text).map_err(|e| ReplayError::Setting {
        setting: String::new(),
        reason: format!("the launch file does not parse: {e}"),
    })?;
    for setting in settings {
        let fail = |reason: String| ReplayError::Setting {
            setting: setting.clone(),
            reason,
        };
        let (path, value) = setting
            .split_once('=')
            .ok_or_else(|| fail("expected KEY.PATH=VALUE".to_string()))?;
        let value = parse_value(value.trim());
        auv_launch::set_key(&mut table, path, value, auv_launch::MissingTables::Refuse)
            .map_err(fail)?;
    }
    toml::to_string(&table).map_err(|e| ReplayError::Setting {
        setting: settings.join(" "),
        reason: e.to_string(),
    })
}

/// A TOML value, or the text as a string when it is not one.
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAUNCH: &str =
        "[mission]\nname = \"m\"\n\n[planner.algorithm]\nkind = \"vff\"\ngain = 1.0\n";

    /// Applying `settings` to [`LAUNCH`] gives a table where `key` (dotted) is `expected`
    /// (TOML), or fails with a message containing `expected`.
    fn check(settings: &[&str], key: &str, expected: Result<&str, &str>) {
        let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
        let got = apply_settings(LAUNCH, &settings);
        match (got, expected) {
            (Ok(text), Ok(value)) => {
                let table: toml::Value = toml::from_str(&text).expect("toml");
                let mut at = &table;
                for k in key.split('.') {
                    at = &at[k];
                }
                assert_eq!(at, &parse_value(value), "{settings:?}");
            }
            (Err(e), Err(part)) => assert!(e.to_string().contains(part), "{e}"),
            (got, expected) => panic!("{settings:?}: {got:?}, expected {expected:?}"),
        }
    }

    #[test]
    fn settings_change_one_key() {
        check(
            &["planner.algorithm.gain=2.5"],
            "planner.algorithm.gain",
            Ok("2.5"),
        );
        check(
            &["planner.algorithm.gain = 3"],
            "planner.algorithm.gain",
            Ok("3"),
        );
        check(&["mission.name=other"], "mission.name", Ok("\"other\""));
        check(
            &["mission.clock=\"realtime\""],
            "mission.clock",
            Ok("\"realtime\""),
        );
        check(
            &["planner.algorithm.gain=2", "planner.algorithm.gain=4"],
            "planner.algorithm.gain",
            Ok("4"),
        );
        check(&["planner.x.y=1"], "", Err("no `planner.x`"));
        check(
            &["mission.name.x=1"],
            "",
            Err("`mission.name` is not a table"),
        );
        check(&["planner.algorithm.gain"], "", Err("KEY.PATH=VALUE"));
        check(&["planner..gain=1"], "", Err("not a key path"));
        assert_eq!(apply_settings(LAUNCH, &[]).expect("unchanged"), LAUNCH);
    }
}
