//! The planner's configuration: the mission (waypoints), the vehicle and avoidance geometry, the
//! command limits and the algorithm that chooses the force magnitudes.

mod error;
pub mod extensions;
pub mod mvff;
pub mod rules;
pub mod terms;

use auv_vocabulary::check;
use serde::{Deserialize, Serialize};

pub use error::PlannerConfigError;
use extensions::ExtensionsConfig;
use mvff::MvffConfig;

/// Lengths at or below this are treated as zero (a numerical threshold, not a tunable), m: two
/// waypoints closer than this make no leg.
pub const LENGTH_EPSILON_M: f64 = 1e-9;

/// Everything the planner needs to know before the first cycle.
///
/// Read from the launch file (TOML); unknown keys are refused, every key is required (the
/// MVFF's tables have defaults, see [`MvffConfig`]).
///
/// ```toml
/// waypoints_m = [[100.0, -100.0, 100.0], [500.0, -500.0, 500.0]]
/// acceptance_radius_m = 10.0
/// vehicle_radius_m = 20.0
/// avoidance_radius_m = 150.0
/// max_pitch_cmd_deg = 45.0
///
/// [algorithm]
/// kind = "vff"
/// attract_magnitude = 1.0
/// track_magnitude = 0.3
/// repulse_magnitude = 2.0
/// ```
///
/// or `algorithm = { kind = "mvff" }` (every MVFF table at its default), or a full
/// `[algorithm]` table with `kind = "mvff"` and the sub-tables of [`MvffConfig`].
///
/// # Radii: the paper's circles and this configuration
///
/// The paper draws three circles: the vehicle's circle (20 m), each obstacle's circle or sphere
/// (60 m) and the "obstacle avoiding circle" of radius r centred on the vehicle, "the onset of
/// the obstacle avoidance action": obstacles outside it are ignored, obstacles inside it repel.
///
/// * [`vehicle_radius_m`](Self::vehicle_radius_m) is the vehicle's circle. A *collision* in the
///   paper's sense is the vehicle circle meeting an obstacle sphere, i.e. a centre distance
///   below `vehicle_radius_m + obstacle radius` (80 m in the paper). The planner reports the
///   margin as `auv_planner::ObstacleGeometry::clearance_m`; it does
///   not use the vehicle radius to decide anything else.
/// * [`avoidance_radius_m`](Self::avoidance_radius_m) is the paper's r, measured between the
///   vehicle's centre and the obstacle's **centre**: an obstacle repels while that distance is
///   below it. If one prefers to read the paper's r as measured to the obstacle's *surface*,
///   then `avoidance_radius_m = r + obstacle radius`. For avoidance to start before a collision
///   the onset must exceed `vehicle_radius_m + obstacle radius`; the difference is the distance
///   the vehicle has to turn away in (default 150 m: 70 m beyond the paper's 80 m collision
///   distance). The paper's guarantee ("no obstacle within the circle at the onset" implies no
///   collision) holds only if that margin covers the vehicle's turning response.
/// * The obstacle's own radius is per obstacle, an input
///   (`auv_planner::ObstacleInput::radius_m`, 60 m in the paper), not
///   configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// Waypoints in NED (x north, y east, z down), m. At least two; consecutive waypoints must
    /// differ. The track is the polyline through them; the vehicle starts on the first leg,
    /// heading for the second waypoint.
    pub waypoints_m: Vec<[f64; 3]>,
    /// A leg is finished (and, on the last leg, the mission complete) when the vehicle is
    /// within this distance of the leg's end waypoint, or when its along-track position passes
    /// the leg's end, m. Must be positive.
    pub acceptance_radius_m: f64,
    /// Radius of the vehicle's circle (paper: 20 m), m. Used for the clearance figures (and
    /// through them by the MVFF, whose d_rel is the clearance). Must be non-negative.
    pub vehicle_radius_m: f64,
    /// Onset of avoidance: an obstacle is considered while the distance between the vehicle's
    /// centre and the obstacle's centre is below this, m. Must exceed `vehicle_radius_m`.
    pub avoidance_radius_m: f64,
    /// Limit of the pitch command, both ways, deg. In (0, 90]. The paper's track dives at
    /// 35.3 deg, so anything below that cannot follow it.
    pub max_pitch_cmd_deg: f64,
    /// The algorithm that decides the magnitudes alpha, beta and gamma of the forces.
    pub algorithm: Algorithm,
    /// The layers around the paper's method (arrival, track, guard; see
    /// [`extensions`]). Left out: all on. `profile = "paper"`: the paper's method alone.
    #[serde(default)]
    pub extensions: ExtensionsConfig,
}

/// How the magnitudes alpha (attraction), beta (track keeping) and gamma (repulsion, per
/// obstacle) are chosen. The forces themselves are assembled the same way for every algorithm
/// (see `auv_planner::assemble_forces`).
///
/// Tagged by `kind` in the launch file: `kind = "vff"` or `kind = "mvff"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Algorithm {
    /// The paper's baseline virtual force field with constant magnitudes.
    Vff(VffConfig),
    /// The paper's fuzzy MVFF: alpha, beta and gamma from Tables I to III (see
    /// `auv_planner::mvff`). Boxed: its term sets make it far larger than the VFF's three numbers.
    Mvff(Box<MvffConfig>),
}

/// The virtual force field with constant magnitudes (paper Eq. 1, with the track force of
/// Eq. 2): `R = attract_magnitude * e_a + track_magnitude * e_p + sum_i repulse_magnitude *
/// e_ri`.
///
/// `track_magnitude = 0` is the paper's pure VFF (Eq. 1, no track keeping: the vehicle heads
/// for the next waypoint from wherever it is), the baseline of the paper's Fig. 16. A positive
/// `track_magnitude` adds the perpendicular force F_p that pulls the vehicle back onto the track.
///
/// The magnitudes are dimensionless: only the direction of the resultant is used.
///
/// Inside the avoidance sphere of a single obstacle the resultant has an outward radial
/// component of at least `repulse_magnitude - attract_magnitude - track_magnitude`; choosing
/// `repulse_magnitude` above the sum of the other two therefore makes every command point away
/// from that obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VffConfig {
    /// alpha: magnitude of the attractive force toward the leg's end waypoint. Positive.
    pub attract_magnitude: f64,
    /// beta: magnitude of the track-keeping force perpendicular to the track. Non-negative;
    /// zero gives the paper's pure VFF.
    pub track_magnitude: f64,
    /// gamma: magnitude of the repulsive force of each obstacle inside the avoidance sphere.
    /// Non-negative.
    pub repulse_magnitude: f64,
}

/// Requirement texts, shared by the checks and the messages.
const POSITIVE: &str = "finite and > 0";
const NON_NEGATIVE: &str = "finite and >= 0";
const PITCH_RANGE: &str = "finite, > 0 and <= 90";
/// The largest meaningful pitch limit: straight up or down, deg.
const MAX_PITCH_LIMIT_DEG: f64 = 90.0;

/// `value` of `field` is a finite number above 0 (the shared [`check::positive`]); refused as the
/// planner says it.
fn positive(field: &'static str, value: f64) -> Result<(), PlannerConfigError> {
    check::positive(field, value).map_err(|_| PlannerConfigError::InvalidValue {
        field,
        value,
        requirement: POSITIVE,
    })
}

/// `value` of `field` is a finite number (the shared [`check::finite`]) not below 0; refused as
/// the planner says it.
fn non_negative(field: &'static str, value: f64) -> Result<(), PlannerConfigError> {
    match check::finite(field, value) {
        Ok(()) if value >= 0.0 => Ok(()),
        _ => Err(PlannerConfigError::InvalidValue {
            field,
            value,
            requirement: NON_NEGATIVE,
        }),
    }
}

impl PlannerConfig {
    /// Checks every value; the first problem found is returned.
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        positive("acceptance_radius_m", self.acceptance_radius_m)?;
        non_negative("vehicle_radius_m", self.vehicle_radius_m)?;
        positive("avoidance_radius_m", self.avoidance_radius_m)?;
        if self.avoidance_radius_m <= self.vehicle_radius_m {
            return Err(PlannerConfigError::AvoidanceInsideVehicle {
                avoidance_radius_m: self.avoidance_radius_m,
                vehicle_radius_m: self.vehicle_radius_m,
            });
        }
        let pitch = self.max_pitch_cmd_deg;
        if !(check::positive("max_pitch_cmd_deg", pitch).is_ok() && pitch <= MAX_PITCH_LIMIT_DEG) {
            return Err(PlannerConfigError::InvalidValue {
                field: "max_pitch_cmd_deg",
                value: pitch,
                requirement: PITCH_RANGE,
            });
        }
        self.validate_waypoints()?;
        self.extensions.validate()?;
        self.algorithm.validate()
    }

    fn validate_waypoints(&self) -> Result<(), PlannerConfigError> {
        let count = self.waypoints_m.len();
        if count < 2 {
            return Err(PlannerConfigError::TooFewWaypoints { count });
        }
        for (index, value) in self.waypoints_m.iter().enumerate() {
            if !value.iter().all(|c| c.is_finite()) {
                return Err(PlannerConfigError::NonFiniteWaypoint {
                    index,
                    value: *value,
                });
            }
        }
        for (index, pair) in self.waypoints_m.windows(2).enumerate() {
            let length_sq: f64 = pair[0]
                .iter()
                .zip(pair[1].iter())
                .map(|(a, b)| (b - a) * (b - a))
                .sum();
            if length_sq.sqrt() <= LENGTH_EPSILON_M {
                return Err(PlannerConfigError::DuplicateWaypoint { index });
            }
        }
        Ok(())
    }

    /// The pitch limit in radians.
    pub fn max_pitch_cmd_rad(&self) -> f64 {
        self.max_pitch_cmd_deg.to_radians()
    }
}

impl Algorithm {
    /// Checks the algorithm's own values.
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        match self {
            Algorithm::Vff(vff) => vff.validate(),
            Algorithm::Mvff(mvff) => mvff.validate(),
        }
    }
}

impl VffConfig {
    /// Checks the magnitudes: attraction positive (otherwise nothing drives the vehicle to the
    /// goal), the others non-negative.
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        positive("algorithm.attract_magnitude", self.attract_magnitude)?;
        non_negative("algorithm.track_magnitude", self.track_magnitude)?;
        non_negative("algorithm.repulse_magnitude", self.repulse_magnitude)
    }
}

/// The paper's Fig. 16/17 track (waypoints 1 and 2, converted to NED: z is depth, so the paper's
/// z = -100 m becomes 100 m).
const PAPER_WAYPOINTS_NED_M: [[f64; 3]; 2] = [[100.0, -100.0, 100.0], [500.0, -500.0, 500.0]];

impl Default for PlannerConfig {
    /// The paper's scenario with VFF and track keeping:
    ///
    /// * `waypoints_m`: the paper's two waypoints in NED.
    /// * `acceptance_radius_m = 10`: half the vehicle circle, about two lengths of the 5.3 m
    ///   vehicle; the along-track rule finishes a leg the vehicle misses laterally.
    /// * `vehicle_radius_m = 20`: the paper's vehicle circle.
    /// * `avoidance_radius_m = 150`: the paper's 80 m collision distance (20 m + 60 m) plus
    ///   70 m, about half a minute of travel at 3 m/s, for the turn.
    /// * `max_pitch_cmd_deg = 45`: above the paper track's 35.3 deg dive, with room to return
    ///   to the track.
    /// * `algorithm`: [`VffConfig::default`].
    /// * `extensions`: every layer on ([`ExtensionsConfig::default`]).
    fn default() -> Self {
        Self {
            waypoints_m: PAPER_WAYPOINTS_NED_M.to_vec(),
            acceptance_radius_m: 10.0,
            vehicle_radius_m: auv_vocabulary::paper::VEHICLE_RADIUS_M,
            avoidance_radius_m: auv_vocabulary::paper::AVOIDANCE_ONSET_M,
            max_pitch_cmd_deg: 45.0,
            algorithm: Algorithm::default(),
            extensions: ExtensionsConfig::default(),
        }
    }
}

impl Default for Algorithm {
    fn default() -> Self {
        Algorithm::Vff(VffConfig::default())
    }
}

impl Default for VffConfig {
    /// `attract = 1` (the unit), `track = 0.3` (returns to the track at about
    /// atan(0.3) = 17 deg, gentle enough not to fight an avoidance manoeuvre for long),
    /// `repulse = 2` (above attract + track = 1.3, so inside the avoidance sphere of one
    /// obstacle every command points away from it).
    fn default() -> Self {
        Self {
            attract_magnitude: 1.0,
            track_magnitude: 0.3,
            repulse_magnitude: 2.0,
        }
    }
}
