//! The runs of a campaign: [`plan`] turns a [`CampaignFile`] and its base launch file into
//! [`RunSpec`]s, each a complete, standalone launch text (the base with the encounter, the
//! variant and the grid point applied), validated by the supervisor's own launch-file checks
//! before anything runs.

use serde::{Deserialize, Serialize};
use std::path::Path;

use auv_launch::LaunchFile;
use auv_launch::{set_key, MissingTables};

use crate::encounter::{derived_seed, generate, Encounter};
use crate::spec::{CampaignError, CampaignFile};

/// Folder of a run's log, relative to the run's own folder (the runs' working directory).
pub const RUN_LOG_DIR: &str = "logs";

/// Added to the campaign seed for the sensor seeds, so that they are not the encounters'.
const SENSOR_STREAM: u64 = 0x5EED_50AA;

/// One run of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Its number: encounters vary slowest, then variants, then grid points.
    pub index: usize,
    /// Its name: the campaign's name and the index (`encounters-0042`), also the mission's.
    pub name: String,
    /// The encounter, when the campaign generates them.
    pub encounter: Option<Encounter>,
    /// The variant's name.
    pub variant: String,
    /// The grid point's label (empty without a grid).
    pub grid: String,
    /// The complete launch text.
    pub launch_text: String,
    /// A hash of `launch_text` (FNV-1a, 64 bits, hex): a result is reused only for the same.
    pub launch_hash: String,
}

impl RunSpec {
    /// The variant and grid point, as the report groups runs: `variant` or `variant/grid`.
    pub fn label(&self) -> String {
        if self.grid.is_empty() {
            self.variant.clone()
        } else {
            format!("{}/{}", self.variant, self.grid)
        }
    }
}

/// FNV-1a over `bytes`, as 16 hex digits: a stable identity of a text across builds.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn toml_array3(v: &[f64; 3]) -> toml::Value {
    toml::Value::Array(v.iter().map(|c| toml::Value::Float(*c)).collect())
}

/// Puts `encounter` into the launch table: the vehicle's start, the track and the obstacles.
fn apply_encounter(table: &mut toml::Table, encounter: &Encounter) -> Result<(), String> {
    let put =
        |t: &mut toml::Table, key: &str, v: toml::Value| set_key(t, key, v, MissingTables::Create);
    put(table, "vehicle.position_m", toml_array3(&encounter.start_m))?;
    put(
        table,
        "vehicle.heading_deg",
        toml::Value::Float(encounter.heading_deg),
    )?;
    put(
        table,
        "vehicle.pitch_deg",
        toml::Value::Float(encounter.pitch_deg),
    )?;
    put(
        table,
        "planner.waypoints_m",
        toml::Value::Array(encounter.waypoints_m.iter().map(toml_array3).collect()),
    )?;
    let obstacles = encounter
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let mut t = toml::Table::new();
            t.insert("id".into(), toml::Value::Integer(i as i64 + 1));
            t.insert("position_m".into(), toml_array3(&o.position_m));
            t.insert("velocity_mps".into(), toml_array3(&o.velocity_mps));
            t.insert("radius_m".into(), toml::Value::Float(o.radius_m));
            toml::Value::Table(t)
        })
        .collect();
    table.insert("obstacles".into(), toml::Value::Array(obstacles));
    Ok(())
}

fn is_realistic_sonar(table: &toml::Table) -> bool {
    table
        .get("sonar")
        .and_then(|s| s.get("model"))
        .and_then(toml::Value::as_str)
        == Some("realistic")
}

/// Every run of `file` (read from `campaign_path`) on the base launch text `base_text` (read
/// from `base_path`), each launch text checked as `auv run` would check it.
pub fn plan(
    file: &CampaignFile,
    campaign_path: &Path,
    base_path: &Path,
    base_text: &str,
) -> Result<Vec<RunSpec>, CampaignError> {
    let invalid = |key: String, message: String| CampaignError::Invalid {
        file: campaign_path.to_path_buf(),
        line: 1,
        key,
        message,
    };
    let base: toml::Table = toml::from_str(base_text).map_err(|e| CampaignError::Invalid {
        file: base_path.to_path_buf(),
        line: 1,
        key: String::new(),
        message: e.message().to_string(),
    })?;
    let encounters: Vec<Option<Encounter>> = match &file.encounters {
        Some(spec) => generate(spec, file.campaign.seed)
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None],
    };
    let variants = file.variants();
    let points = file.grid_points();
    let mut runs = Vec::with_capacity(encounters.len() * variants.len() * points.len());
    for encounter in &encounters {
        for variant in &variants {
            for (grid, sets) in &points {
                let index = runs.len();
                let name = format!("{}-{index:04}", file.campaign.name);
                let mut table = base.clone();
                if let Some(e) = encounter {
                    apply_encounter(&mut table, e).map_err(|m| invalid("encounters".into(), m))?;
                }
                for (key, value) in &variant.set {
                    set_key(&mut table, key, value.clone(), MissingTables::Create)
                        .map_err(|m| invalid(format!("variants.{}.set.{key}", variant.name), m))?;
                }
                for (key, value) in sets {
                    set_key(&mut table, key, value.clone(), MissingTables::Create)
                        .map_err(|m| invalid(format!("grid.{key}"), m))?;
                }
                let set = |t: &mut toml::Table, key: &str, v: toml::Value| {
                    set_key(t, key, v, MissingTables::Create).map_err(|m| invalid(key.into(), m))
                };
                set(
                    &mut table,
                    "mission.name",
                    toml::Value::String(name.clone()),
                )?;
                set(
                    &mut table,
                    "logger.dir",
                    toml::Value::String(RUN_LOG_DIR.into()),
                )?;
                let sensor_seeded = table.get("sonar").and_then(|s| s.get("seed")).is_some();
                if is_realistic_sonar(&table) && !sensor_seeded {
                    // The same encounter sees the same sensor noise in every variant.
                    let stream = encounter.as_ref().map_or(0, |e| e.index) as u64;
                    let seed = derived_seed(file.campaign.seed.wrapping_add(SENSOR_STREAM), stream);
                    // TOML integers are signed: keep the seed within i64.
                    set(
                        &mut table,
                        "sonar.seed",
                        toml::Value::Integer((seed >> 1) as i64),
                    )?;
                }
                let launch_text =
                    toml::to_string(&table).map_err(|e| invalid(String::new(), e.to_string()))?;
                let launch_path = campaign_path.with_file_name(format!("{name}.toml"));
                LaunchFile::parse(&launch_path, &launch_text).map_err(|e| {
                    invalid(
                        format!(
                            "run {name} ({}{})",
                            variant.name,
                            if grid.is_empty() {
                                String::new()
                            } else {
                                format!(", {grid}")
                            }
                        ),
                        e.to_string(),
                    )
                })?;
                runs.push(RunSpec {
                    index,
                    name,
                    encounter: encounter.clone(),
                    variant: variant.name.clone(),
                    grid: grid.clone(),
                    launch_hash: fnv1a_hex(launch_text.as_bytes()),
                    launch_text,
                });
            }
        }
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encounter::EncounterSpec;
    use std::path::PathBuf;

    fn campaigns_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../campaigns")
    }

    /// Plans campaign `text` (as if read from `campaigns/plan_test.toml`) on the real base
    /// launch file.
    fn plan_text(text: &str) -> Result<Vec<RunSpec>, CampaignError> {
        let dir = campaigns_dir();
        let campaign_path = dir.join("plan_test.toml");
        let base_path = dir.join("encounter_base.toml");
        let base_text = std::fs::read_to_string(&base_path).unwrap();
        let file = CampaignFile::parse(&campaign_path, text).unwrap();
        plan(&file, &campaign_path, &base_path, &base_text)
    }

    const CAMPAIGN: &str = r#"
[campaign]
name = "pt"
base = "encounter_base.toml"
seed = 11

[[variants]]
name = "default"
[[variants]]
name = "paper"
set = { "planner.extensions.profile" = "paper" }

[[grid]]
key = "sonar"
values = [{ model = "ideal", range_m = 250.0 }, { model = "realistic" }]
labels = ["ideal", "sonar"]

[encounters]
count = 3
"#;

    fn table(run: &RunSpec) -> toml::Table {
        toml::from_str(&run.launch_text).unwrap()
    }

    fn get<'a>(t: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
        let mut parts = path.split('.');
        let mut at = t.get(parts.next()?)?;
        for p in parts {
            at = at.get(p)?;
        }
        Some(at)
    }

    #[test]
    fn fnv1a_known_answers() {
        for (text, hash) in [
            ("", "cbf29ce484222325"),
            ("a", "af63dc4c8601ec8c"),
            ("foobar", "85944171f73967e8"),
        ] {
            assert_eq!(fnv1a_hex(text.as_bytes()), hash, "{text:?}");
        }
    }

    #[test]
    fn encounters_variants_and_grid_points() {
        let runs = plan_text(CAMPAIGN).unwrap();
        assert_eq!(runs.len(), 3 * 2 * 2);
        let spec = EncounterSpec {
            count: 3,
            ..EncounterSpec::default()
        };
        let encounters = generate(&spec, 11);
        let mut sonar_seeds = vec![None; runs.len()];
        for (i, run) in runs.iter().enumerate() {
            let (k, variant, grid) = (
                i / 4,
                ["default", "paper"][(i / 2) % 2],
                ["ideal", "sonar"][i % 2],
            );
            assert_eq!(run.index, i);
            assert_eq!(run.name, format!("pt-{i:04}"));
            assert_eq!(run.encounter.as_ref(), Some(&encounters[k]), "{}", run.name);
            assert_eq!((run.variant.as_str(), run.grid.as_str()), (variant, grid));
            assert_eq!(run.label(), format!("{variant}/{grid}"));
            assert_eq!(run.launch_hash, fnv1a_hex(run.launch_text.as_bytes()));

            let path = campaigns_dir().join(format!("{}.toml", run.name));
            let launch = LaunchFile::parse(&path, &run.launch_text)
                .unwrap_or_else(|e| panic!("{}: {e}\n{}", run.name, run.launch_text));
            let e = &encounters[k];
            assert_eq!(launch.mission.name, run.name);
            assert_eq!(launch.vehicle.position_m, e.start_m);
            assert_eq!(launch.vehicle.heading_deg, e.heading_deg);
            assert_eq!(launch.vehicle.pitch_deg, e.pitch_deg);
            assert_eq!(launch.planner.waypoints_m, e.waypoints_m);
            assert_eq!(launch.obstacles.len(), e.obstacles.len());
            for (j, (got, want)) in launch.obstacles.iter().zip(&e.obstacles).enumerate() {
                assert_eq!(got.id, j as u32 + 1);
                assert_eq!(
                    (got.position_m, got.velocity_mps, got.radius_m),
                    (want.position_m, want.velocity_mps, want.radius_m)
                );
            }
            // The base's own settings survive.
            assert_eq!(launch.mission.time_limit_s, 800.0);
            assert_eq!(launch.planner.acceptance_radius_m, 10.0);

            let t = table(run);
            assert_eq!(
                get(&t, "logger.dir").and_then(|v| v.as_str()),
                Some(RUN_LOG_DIR)
            );
            let profile = get(&t, "planner.extensions.profile").and_then(|v| v.as_str());
            assert_eq!(
                profile,
                (variant == "paper").then_some("paper"),
                "{}",
                run.name
            );
            let model = get(&t, "sonar.model").and_then(|v| v.as_str());
            assert_eq!(
                model,
                Some(if grid == "ideal" {
                    "ideal"
                } else {
                    "realistic"
                })
            );
            let seed = get(&t, "sonar.seed").map(|v| v.as_integer().unwrap());
            if grid == "ideal" {
                assert_eq!(seed, None, "{}", run.name);
                assert_eq!(
                    get(&t, "sonar.range_m").and_then(|v| v.as_float()),
                    Some(250.0)
                );
            } else {
                assert!(seed.is_some_and(|s| s >= 0), "{}: seed {seed:?}", run.name);
            }
            sonar_seeds[i] = seed;
        }
        // Realistic runs (odd indices): the same seed for the same encounter across variants,
        // another for each encounter.
        for k in 0..3 {
            assert_eq!(
                sonar_seeds[4 * k + 1],
                sonar_seeds[4 * k + 3],
                "encounter {k}"
            );
            for other in k + 1..3 {
                assert_ne!(
                    sonar_seeds[4 * k + 1],
                    sonar_seeds[4 * other + 1],
                    "{k} {other}"
                );
            }
        }
        // Every launch text differs, and planning again gives the same runs.
        let mut hashes: Vec<&str> = runs.iter().map(|r| r.launch_hash.as_str()).collect();
        hashes.sort_unstable();
        hashes.dedup();
        assert_eq!(hashes.len(), runs.len());
        assert_eq!(plan_text(CAMPAIGN).unwrap(), runs);
        // Another campaign seed, other sensor seeds.
        let reseeded = plan_text(&CAMPAIGN.replace("seed = 11", "seed = 12")).unwrap();
        assert_ne!(
            table(&reseeded[1]).get("sonar"),
            table(&runs[1]).get("sonar")
        );
    }

    #[test]
    fn explicit_sensor_seeds_are_kept() {
        // Set in the grid.
        let text = CAMPAIGN.replace(
            r#"{ model = "realistic" }"#,
            r#"{ model = "realistic", seed = 5 }"#,
        );
        let runs = plan_text(&text).unwrap();
        for run in runs.iter().filter(|r| r.grid == "sonar") {
            assert_eq!(
                get(&table(run), "sonar.seed").and_then(|v| v.as_integer()),
                Some(5)
            );
        }
        // Set by a variant.
        let text = r#"
[campaign]
name = "pt"
base = "encounter_base.toml"
[[variants]]
name = "seeded"
set = { "sonar" = { model = "realistic", seed = 9 } }
[[variants]]
name = "unseeded"
set = { "sonar" = { model = "realistic" } }
[encounters]
count = 2
"#;
        let runs = plan_text(text).unwrap();
        assert_eq!(runs.len(), 4);
        for run in &runs {
            let seed = get(&table(run), "sonar.seed").and_then(|v| v.as_integer());
            if run.variant == "seeded" {
                assert_eq!(seed, Some(9), "{}", run.name);
            } else {
                assert!(seed.is_some_and(|s| s != 9), "{}: {seed:?}", run.name);
            }
        }
    }

    #[test]
    fn base_obstacles_without_encounters() {
        let text = "[campaign]\nname = \"solo\"\nbase = \"encounter_base.toml\"\n";
        let runs = plan_text(text).unwrap();
        assert_eq!(runs.len(), 1);
        let run = &runs[0];
        assert_eq!(
            (run.name.as_str(), run.label().as_str()),
            ("solo-0000", "base")
        );
        assert_eq!((run.encounter.as_ref(), run.grid.as_str()), (None, ""));
        let launch = LaunchFile::parse(Path::new("solo-0000.toml"), &run.launch_text).unwrap();
        assert_eq!(launch.vehicle.position_m, [0.0, 0.0, 150.0]);
        assert_eq!(
            launch.planner.waypoints_m,
            [[0.0, 0.0, 150.0], [700.0, 0.0, 150.0]]
        );
        assert!(launch.obstacles.is_empty());
        assert_eq!(launch.mission.name, "solo-0000");
    }

    #[test]
    fn refused_settings_name_the_run_and_key() {
        for (set, needles) in [
            (
                r#""planner.acceptance_radius_m" = -1.0"#,
                &["run pt-0000 (bad)", "planner.acceptance_radius_m"][..],
            ),
            (
                r#""planner.no_such_key" = 1"#,
                &["run pt-0000 (bad)", "no_such_key"][..],
            ),
            (
                r#""mission.name.x" = 1"#,
                &[
                    "variants.bad.set.mission.name.x",
                    "`mission.name` is not a table",
                ][..],
            ),
        ] {
            let text = format!(
                "[campaign]\nname = \"pt\"\nbase = \"encounter_base.toml\"\n\
                 [[variants]]\nname = \"bad\"\nset = {{ {set} }}\n[encounters]\ncount = 2\n"
            );
            let err = plan_text(&text).expect_err(set).to_string();
            assert!(err.contains("plan_test.toml"), "{err}");
            for needle in needles {
                assert!(err.contains(needle), "`{err}` does not name `{needle}`");
            }
        }
        // In a grid, the run names its grid point too.
        let text = "[campaign]\nname = \"pt\"\nbase = \"encounter_base.toml\"\n\
                    [[grid]]\nkey = \"planner.vehicle_radius_m\"\nvalues = [20.0, -5.0]\n";
        let err = plan_text(text).unwrap_err().to_string();
        assert!(err.contains("run pt-0001 (base, -5.0)"), "{err}");
        assert!(err.contains("planner.vehicle_radius_m"), "{err}");
    }

    #[test]
    fn run_labels() {
        let mut run = plan_text("[campaign]\nname = \"l\"\nbase = \"encounter_base.toml\"\n")
            .unwrap()
            .remove(0);
        assert_eq!(run.label(), "base");
        run.grid = "ideal/near".into();
        assert_eq!(run.label(), "base/ideal/near");
    }
}
