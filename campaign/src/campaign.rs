//! A campaign ready to run: [`Campaign::load`] reads the campaign file and its base launch
//! file and plans every run; [`Assessor`] gives each run its encounter's [`Avoidability`]
//! (the kinematic search of [`crate::avoidability`] on the run's own launch file, with the
//! vehicle's limits measured once per plant configuration); [`CampaignReport`] is what a
//! campaign's results add up to, as text and JSON.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use auv_launch::LaunchFile;
use auv_sonar::SonarModel;

use crate::avoidability::{assess, first_seen, Encounter, FieldOfView, SearchConfig, Sphere};
use crate::limits::VehicleLimits;
use crate::plan::{fnv1a_hex, plan, RunSpec};
use crate::result::{Avoidability, RunResult};
use crate::spec::{CampaignError, CampaignFile};
use crate::stats::{summarize, GroupStats, Statistics};

/// A loaded campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// The campaign file.
    pub path: PathBuf,
    /// Its contents.
    pub file: CampaignFile,
    /// The base launch file.
    pub base_path: PathBuf,
    /// Every run.
    pub runs: Vec<RunSpec>,
    /// The campaign's identity: a hash of the campaign file's and the base launch file's
    /// texts.
    pub id: String,
    /// The campaign file's text and the base launch file's.
    pub text: String,
    pub base_text: String,
}

impl Campaign {
    /// Reads `path`, its base launch file, and plans the runs.
    pub fn load(path: &Path) -> Result<Campaign, CampaignError> {
        // A campaign file is read as a launch file is: a regular UTF-8 file of at most 1 MiB.
        let read = auv_launch::read_launch_text;
        let text = read(path).map_err(|e| CampaignError::Unreadable {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let file = CampaignFile::parse(path, &text)?;
        let base_path = path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&file.campaign.base);
        let base_text = read(&base_path).map_err(|e| CampaignError::Unreadable {
            file: base_path.clone(),
            reason: e.to_string(),
        })?;
        Campaign::from_texts(path, &text, &base_path, &base_text)
    }

    /// The campaign of the campaign file `path` whose text is `text`, with the base launch
    /// file `base_path` whose text is `base_text` (as a campaign folder records them).
    pub fn from_texts(
        path: &Path,
        text: &str,
        base_path: &Path,
        base_text: &str,
    ) -> Result<Campaign, CampaignError> {
        let file = CampaignFile::parse(path, text)?;
        let runs = plan(&file, path, base_path, base_text)?;
        let id = fnv1a_hex(format!("{text}\0{base_text}").as_bytes());
        Ok(Campaign {
            path: path.to_path_buf(),
            file,
            base_path: base_path.to_path_buf(),
            runs,
            id,
            text: text.to_string(),
            base_text: base_text.to_string(),
        })
    }
}

/// The least centre distance to keep from a sphere for the sighting to count: the time an
/// obstacle comes within `onset_m` of the nominal vehicle, s (`None`: never).
fn onset_of(start: [f64; 3], velocity: [f64; 3], o: &Sphere, onset_m: f64) -> Option<f64> {
    let r: [f64; 3] = std::array::from_fn(|i| o.position_m[i] - start[i]);
    let w: [f64; 3] = std::array::from_fn(|i| o.velocity_mps[i] - velocity[i]);
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (a, b, c) = (
        dot(&w, &w),
        2.0 * dot(&r, &w),
        dot(&r, &r) - onset_m * onset_m,
    );
    if c <= 0.0 {
        return Some(0.0);
    }
    if a == 0.0 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    (t >= 0.0).then_some(t)
}

/// Computes runs' avoidability, measuring the vehicle's limits once per plant configuration.
#[derive(Debug, Default)]
pub struct Assessor {
    limits: Mutex<HashMap<String, Option<VehicleLimits>>>,
    search: SearchConfig,
}

impl Assessor {
    /// An assessor with the default search.
    pub fn new() -> Assessor {
        Assessor::default()
    }

    fn limits_for(&self, launch: &LaunchFile) -> Option<VehicleLimits> {
        let max_pitch = launch.planner.max_pitch_cmd_deg.to_radians();
        let key = format!("{:?}/{max_pitch}", launch.plant);
        let mut cache = self.limits.lock().unwrap_or_else(|e| e.into_inner());
        *cache
            .entry(key)
            .or_insert_with(|| VehicleLimits::measure(&launch.plant, max_pitch).ok())
    }

    /// The avoidability of `spec`'s encounter and the run's vehicle radius (`None` when the
    /// launch text or the search refuses it, which the plan's checks make impossible).
    pub fn assess(&self, spec: &RunSpec) -> (Option<Avoidability>, f64) {
        let Ok(launch) = LaunchFile::parse(Path::new(&spec.name), &spec.launch_text) else {
            return (None, 0.0);
        };
        let vehicle_radius_m = launch.planner.vehicle_radius_m;
        (self.avoidability(&launch), vehicle_radius_m)
    }

    fn avoidability(&self, launch: &LaunchFile) -> Option<Avoidability> {
        let limits = self.limits_for(launch)?;
        let w = &launch.planner.waypoints_m;
        let direction: [f64; 3] = std::array::from_fn(|i| w[1][i] - w[0][i]);
        let encounter = Encounter {
            start_m: launch.vehicle.position_m,
            direction,
            obstacles: launch
                .obstacles
                .iter()
                .map(|o| Sphere {
                    position_m: o.position_m,
                    velocity_mps: o.velocity_mps,
                    radius_m: o.radius_m,
                })
                .collect(),
            onset_radius_m: launch.planner.avoidance_radius_m,
            vehicle_radius_m: launch.planner.vehicle_radius_m,
        };
        let assessment = assess(&encounter, &limits, &self.search).ok()?;
        let seen_before_onset = match &launch.sonar.model {
            SonarModel::Ideal { .. } => None,
            SonarModel::Realistic(c) => {
                let fov = FieldOfView {
                    range_m: c.max_range_m,
                    half_horizontal_rad: c.half_fov_horizontal_deg.to_radians(),
                    half_vertical_rad: c.half_fov_vertical_deg.to_radians(),
                };
                let seen = first_seen(&encounter, &limits, &fov, None, &self.search).ok()?;
                let norm = direction.iter().map(|c| c * c).sum::<f64>().sqrt();
                let velocity: [f64; 3] =
                    std::array::from_fn(|i| direction[i] / norm * limits.speed_mps);
                Some(encounter.obstacles.iter().zip(&seen).all(|(o, seen)| {
                    match onset_of(encounter.start_m, velocity, o, encounter.onset_radius_m) {
                        None => true,
                        Some(onset) => seen.is_some_and(|t| t <= onset),
                    }
                }))
            }
        };
        Some(Avoidability {
            onset_time_s: assessment.onset_time_s,
            nominal_clearance_m: finite(assessment.nominal_clearance_m),
            best_clearance_m: finite(assessment.best_clearance_m),
            collision_avoidable: assessment.collision_avoidable,
            near_miss_avoidable: assessment.near_miss_avoidable,
            seen_before_onset,
        })
    }
}

/// `value`, or `None` when it is not finite (no obstacle: nothing to clear).
fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

/// A failed run, as the report lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedRun {
    pub name: String,
    pub label: String,
    pub class: Option<String>,
    pub track: Option<String>,
    /// Whether the encounter was avoidable (false: listed apart, not the planner's).
    pub avoidable: bool,
    pub failures: Vec<String>,
    /// The launch file that flies it again.
    pub launch_file: String,
}

/// What a campaign's results add up to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignReport {
    pub name: String,
    /// The campaign's identity (hash of its file and base launch file).
    pub id: String,
    /// Runs in the campaign and runs with a result.
    pub runs: usize,
    pub done: usize,
    pub statistics: Statistics,
    /// Failed runs whose encounter was avoidable, then those whose was not.
    pub failed: Vec<FailedRun>,
    /// Sum of the runs' wall times, s.
    pub run_wall_s: f64,
    /// Every run's result.
    pub results: Vec<RunResult>,
}

impl CampaignReport {
    /// The report of `campaign` with `results`.
    pub fn new(campaign: &Campaign, results: Vec<RunResult>) -> CampaignReport {
        let mut failed: Vec<FailedRun> = results
            .iter()
            .filter(|r| r.failed())
            .map(|r| FailedRun {
                name: r.name.clone(),
                label: r.label.clone(),
                class: r.class.clone(),
                track: r.track.clone(),
                avoidable: r.avoidable(),
                failures: r.failures.clone(),
                launch_file: format!("failures/{}.toml", r.name),
            })
            .collect();
        failed.sort_by_key(|f| !f.avoidable);
        CampaignReport {
            name: campaign.file.campaign.name.clone(),
            id: campaign.id.clone(),
            runs: campaign.runs.len(),
            done: results.len(),
            statistics: summarize(&results),
            failed,
            run_wall_s: results.iter().map(|r| r.wall_s).sum(),
            results,
        }
    }
}

fn opt(v: Option<f64>, precision: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.precision$}"))
}

fn row(f: &mut std::fmt::Formatter<'_>, g: &GroupStats, first: &str) -> std::fmt::Result {
    writeln!(
        f,
        "  {first:<34} {:>4}  {:>5.1}% {:>5.1}% {:>5.1}%  {:>9}  {:>5.1}%  {:>5.1}%  {:>7}  {:>6}  {:>6}",
        g.runs,
        100.0 * g.clear.rate,
        100.0 * g.near_miss.rate,
        100.0 * g.collision.rate,
        format!("{}/{}", g.collision_avoidable.count, g.avoidable),
        100.0 * g.goal_reached.rate,
        100.0 * g.circled.rate,
        opt(g.median_cross_track_outside_m, 1),
        opt(g.median_min_clearance_m, 1),
        opt(g.median_time_s, 0),
    )
}

impl std::fmt::Display for CampaignReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "campaign {} ({}): {} of {} runs done",
            self.name, self.id, self.done, self.runs
        )?;
        let header = format!(
            "  {:<34} {:>4}  {:>6} {:>6} {:>6}  {:>9}  {:>6}  {:>6}  {:>7}  {:>6}  {:>6}",
            "variant / class",
            "runs",
            "clear",
            "near",
            "coll",
            "coll/avd",
            "goal",
            "circle",
            "xt out",
            "clear",
            "time"
        );
        writeln!(f, "{header}")?;
        writeln!(
            f,
            "  {:<34} {:>4}  {:>6} {:>6} {:>6}  {:>9}  {:>6}  {:>6}  {:>7}  {:>6}  {:>6}",
            "", "", "", "", "", "avoidable", "", "", "med m", "med m", "med s"
        )?;
        for g in &self.statistics.by_label {
            row(f, g, &g.label)?;
            for c in self
                .statistics
                .by_label_and_class
                .iter()
                .filter(|c| c.label == g.label)
            {
                row(f, c, &format!("  {}", c.class.as_deref().unwrap_or("")))?;
            }
        }
        writeln!(f, "  rates with their 95 % Wilson intervals, per variant:")?;
        for g in &self.statistics.by_label {
            writeln!(
                f,
                "  {:<20} collision {}; in avoidable encounters {}; near miss or worse where avoidable {}; goal {}; circled {}",
                g.label, g.collision, g.collision_avoidable, g.near_miss_avoidable, g.goal_reached, g.circled
            )?;
        }
        let (planner, apart): (Vec<&FailedRun>, Vec<&FailedRun>) =
            self.failed.iter().partition(|r| r.avoidable);
        for (title, list) in [
            ("failed runs (avoidable encounters)", planner),
            ("failed runs whose encounter was not avoidable", apart),
        ] {
            if list.is_empty() {
                continue;
            }
            writeln!(f, "  {title}: {}", list.len())?;
            for r in list {
                writeln!(
                    f,
                    "    {} [{} {} {}] {}: {}",
                    r.name,
                    r.label,
                    r.class.as_deref().unwrap_or("-"),
                    r.track.as_deref().unwrap_or("-"),
                    r.launch_file,
                    r.failures.join("; ")
                )?;
            }
        }
        Ok(())
    }
}
