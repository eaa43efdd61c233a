//! The paper's fuzzy Modified Virtual Force Field (MVFF): alpha, beta and each gamma_i from
//! Mamdani inference over the paper's Tables I to III, in the horizontal and the vertical
//! plane, each plane with its own scaling ([`PlaneScaling`]) and the same term sets
//! ([`TermSets`]) and rules ([`rules`]). The forces are then assembled as for every algorithm
//! (`F_a = alpha e_a`, `F_p = beta e_p`, `F_ri = gamma_i e_ri`, paper Eqs. 2 and 3, by
//! [`assemble_forces`](crate::assemble_forces)): the horizontal magnitude scales the x and y
//! parts of each unit vector, the vertical one its z part.
//!
//! # The inputs, per plane, and why
//!
//! The track figures come from [`TrackGeometry`]: the vehicle's shortest distance to the
//! track and its offsets in the leg's path frame. The horizontal plane's signed offset is the
//! one to the right of the track (`cross_track_right_m`, purely horizontal, corrected by
//! heading), the vertical plane's the one below it in the leg's vertical plane
//! (`cross_track_down_m`, corrected by pitch).
//!
//! * **d_alpha** = distance from the track / `d_alpha_m`: Table I's rows are "the distance",
//!   read as the shortest (3D) distance from the track, `cross_track_error_m`, the same in
//!   both planes and scaled per plane. Why not each plane's own offset: alpha multiplies e_a,
//!   "directed towards the next waypoint"; a horizontal alpha different from the vertical
//!   one turns F_a away from the waypoint (on the paper's track, diving at 35 deg, 10 m of
//!   vertical offset alone made the attraction dive 9 deg shallower than the track and the
//!   vehicle settled 10 m off it). With one distance, equal plane scalings keep F_a on e_a
//!   and alpha only weighs attraction against track keeping, as the table means.
//! * **v_alpha** = |rate of that distance| / `v_alpha_mps`: the paper only says "velocity".
//!   Chosen: the vehicle's speed **across** the track (toward or away from it), the rate of
//!   d_alpha, so that (d_alpha, v_alpha) is the phase plane of the approach, as
//!   (e_beta, Delta e_beta) is for beta. Table I makes alpha the same for every v_alpha;
//!   v_alpha acts only through the height of its term set (with the default sets, whose
//!   degrees add up to 1, the largest degree lies between 0.5 and 1 and caps the clip
//!   levels). The along-track speed would be the other reading; with a constant surge it
//!   only says how well the vehicle is aligned, which d_alpha and beta already cover.
//! * **e_beta** = offset / `e_beta_m`, signed: positive right of (below) the track.
//!   **Delta e_beta** = offset rate / `de_beta_mps`, with the same sign convention, so
//!   e_beta and Delta e_beta of one sign mean moving away from the track.
//! * **beta's sign**: Table II's outputs {Z, S, B} are magnitudes and Eq. 3 directs F_p along
//!   e_p, "directed towards the predefined track" (already the unit vector from the vehicle
//!   to the track). So beta >= 0 and its direction is always e_p; the sign of e_beta enters
//!   only through the rules: B when the vehicle moves away from the track (signs equal), Z
//!   when it already returns at the rate `offset * de_beta_mps / e_beta_m` (the table's
//!   anti-diagonal), S between. beta never pushes away from the track: an approach is braked
//!   by beta fading (Z), which is the paper's "reduce oscillation". (A signed reading, pushing
//!   away when the approach is fast, would switch sign across the anti-diagonal, where min-max
//!   inference leaves beta at about a quarter of its range: a chattering sliding mode.)
//! * **d_rel** = clearance / `d_rel_m`: the centre distance less the obstacle's radius (per
//!   track) and the vehicle's circle ([`ObstacleGeometry::clearance_m`]), so that "Near" is
//!   measured from the paper's collision (the circle meeting the sphere), whatever the
//!   obstacle's size. Negative clearances count as 0 (fully Near).
//! * **Delta d_rel** = d_rel rate / `dd_rel_mps`: negative while closing ("N").
//! * **theta_obs** = the obstacle's bearing / pi, **phi_obs** = the direction of its motion
//!   relative to the vehicle / pi ([`ObstacleGeometry`]: relative velocity, the motion seen
//!   from the vehicle, so a static obstacle ahead moves "astern", LB/RB, and Table III's
//!   LB/RB rows are the rows of static obstacles). Horizontal plane: from the heading,
//!   positive to starboard = the paper's R side. Vertical plane: from the nose in the
//!   vertical plane of the heading, positive up = R. The tables are mirror-symmetric
//!   (swapping L and R in both theta_obs and phi_obs leaves every cell unchanged), so this
//!   choice of side changes no output.
//!
//! Every obstacle inside the avoidance sphere counts, moving or static, in 3D: each gets its
//! own gamma_i per plane.
//!
//! # Outputs
//!
//! The centroid of the aggregated output set, times the plane's gain. With the default
//! output sets the centroid is exactly the peak of a term that holds alone: beta and gamma
//! lie in [0, 1] ("Z" alone is exactly 0), alpha in [1/3, 1] (its "Z" is "small", never 0;
//! see [`TermSets`]). If no rule fires (impossible for finite inputs, since the input sets must
//! cover their universes; the planner passes only finite values) alpha and beta are 0 and
//! gamma is its gain, the side of safety.

pub use auv_stage_config::planner::mvff::{
    evenly_spaced_input, evenly_spaced_output, input_terms, MvffConfig, PlaneScaling, TermSets,
};
pub use auv_stage_config::planner::rules;

use std::f64::consts::PI;

use crate::forces::{Magnitudes, PlaneMagnitude};
use crate::fuzzy::{FuzzySystem, LinguisticVariable, Rule, TermConfig};
use crate::geometry::{ObstacleGeometry, TrackGeometry};
use crate::situation::Situation;
use crate::PlannerConfigError;
use crate::MAX_OBSTACLES;
use auv_stage_config::planner::mvff::{term_set_key, universe};

/// The MVFF, built (validated, term sets compiled, rule tables laid out) from an
/// [`MvffConfig`]. Evaluating it does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct Mvff {
    horizontal: PlaneScaling,
    vertical: PlaneScaling,
    alpha: FuzzySystem,
    beta: FuzzySystem,
    gamma: FuzzySystem,
}

/// A plane of control.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// Heading: the x and y parts of the forces.
    Horizontal,
    /// Pitch: the z part of the forces.
    Vertical,
}

fn input(
    name: &str,
    terms: &[TermConfig],
    (lo, hi): (f64, f64),
) -> Result<LinguisticVariable, PlannerConfigError> {
    Ok(LinguisticVariable::input(
        &term_set_key(name),
        terms,
        lo,
        hi,
    )?)
}

fn output(name: &str, terms: &[TermConfig]) -> Result<LinguisticVariable, PlannerConfigError> {
    Ok(LinguisticVariable::output(&term_set_key(name), terms)?)
}

impl Mvff {
    /// Checks ([`MvffConfig::validate`]) and compiles `config`: term sets into variables, the
    /// paper's rule tables into rule bases.
    pub fn new(config: &MvffConfig) -> Result<Mvff, PlannerConfigError> {
        config.validate()?;
        let t = &config.terms;
        let alpha_rules = rules::alpha_rules();
        let alpha = FuzzySystem::new(
            vec![
                input("d_alpha", &t.d_alpha, universe::UNSIGNED)?,
                input("v_alpha", &t.v_alpha, universe::UNSIGNED)?,
            ],
            output("alpha", &t.alpha)?,
            &as_rules(&alpha_rules),
        )?;
        let beta_rules = rules::beta_rules();
        let beta = FuzzySystem::new(
            vec![
                input("e_beta", &t.e_beta, universe::SIGNED)?,
                input("de_beta", &t.de_beta, universe::SIGNED)?,
            ],
            output("beta", &t.beta)?,
            &as_rules(&beta_rules),
        )?;
        let gamma_rules = rules::gamma_rules();
        let gamma = FuzzySystem::new(
            vec![
                input("d_rel", &t.d_rel, universe::UNSIGNED)?,
                input("dd_rel", &t.dd_rel, universe::SIGNED)?,
                input("theta_obs", &t.theta_obs, universe::SIGNED)?,
                input("phi_obs", &t.phi_obs, universe::SIGNED)?,
            ],
            output("gamma", &t.gamma)?,
            &as_rules(&gamma_rules),
        )?;
        Ok(Mvff {
            horizontal: config.horizontal,
            vertical: config.vertical,
            alpha,
            beta,
            gamma,
        })
    }

    /// The alpha system: inputs (d_alpha, v_alpha), Table I.
    pub fn alpha_system(&self) -> &FuzzySystem {
        &self.alpha
    }

    /// The beta system: inputs (e_beta, Delta e_beta), Table II.
    pub fn beta_system(&self) -> &FuzzySystem {
        &self.beta
    }

    /// The gamma system: inputs (d_rel, Delta d_rel, theta_obs, phi_obs), Table III.
    pub fn gamma_system(&self) -> &FuzzySystem {
        &self.gamma
    }

    /// The scaling of `plane`.
    pub fn scaling(&self, plane: Plane) -> &PlaneScaling {
        match plane {
            Plane::Horizontal => &self.horizontal,
            Plane::Vertical => &self.vertical,
        }
    }

    /// alpha in `plane` for the vehicle's distance from the track (m) and its rate (m/s).
    pub fn alpha(&self, plane: Plane, distance_m: f64, distance_rate_mps: f64) -> f64 {
        let s = self.scaling(plane);
        let x = [
            distance_m.abs() / s.d_alpha_m,
            distance_rate_mps.abs() / s.v_alpha_mps,
        ];
        s.alpha_gain * self.alpha.evaluate(&x).unwrap_or(0.0)
    }

    /// beta in `plane` for the vehicle's signed offset from the track (m; positive right of
    /// or below it) and its rate (m/s).
    pub fn beta(&self, plane: Plane, offset_m: f64, offset_rate_mps: f64) -> f64 {
        let s = self.scaling(plane);
        let x = [offset_m / s.e_beta_m, offset_rate_mps / s.de_beta_mps];
        s.beta_gain * self.beta.evaluate(&x).unwrap_or(0.0)
    }

    /// gamma in `plane` for an obstacle at `clearance_m` (centre distance minus both radii),
    /// closing at `-range_rate_mps`, at bearing `theta_rad` and moving (relative to the
    /// vehicle) toward `phi_rad`, both in that plane.
    pub fn gamma(
        &self,
        plane: Plane,
        clearance_m: f64,
        range_rate_mps: f64,
        theta_rad: f64,
        phi_rad: f64,
    ) -> f64 {
        let s = self.scaling(plane);
        let x = [
            clearance_m / s.d_rel_m,
            range_rate_mps / s.dd_rel_mps,
            theta_rad / PI,
            phi_rad / PI,
        ];
        s.gamma_gain * self.gamma.evaluate(&x).unwrap_or(1.0)
    }

    fn track_magnitudes(&self, track: &TrackGeometry) -> (PlaneMagnitude, PlaneMagnitude) {
        let (right, right_rate) = (track.cross_track_right_m, track.cross_track_right_rate_mps);
        let (down, down_rate) = (track.cross_track_down_m, track.cross_track_down_rate_mps);
        let (distance, distance_rate) =
            (track.cross_track_error_m, track.cross_track_error_rate_mps);
        (
            PlaneMagnitude {
                horizontal: self.alpha(Plane::Horizontal, distance, distance_rate),
                vertical: self.alpha(Plane::Vertical, distance, distance_rate),
            },
            PlaneMagnitude {
                horizontal: self.beta(Plane::Horizontal, right, right_rate),
                vertical: self.beta(Plane::Vertical, down, down_rate),
            },
        )
    }

    /// gamma_i of one obstacle in both planes.
    pub fn obstacle_magnitude(&self, o: &ObstacleGeometry) -> PlaneMagnitude {
        PlaneMagnitude {
            horizontal: self.gamma(
                Plane::Horizontal,
                o.clearance_m,
                o.d_rel_rate_mps,
                o.theta_obs_horizontal_rad,
                o.phi_obs_horizontal_rad,
            ),
            vertical: self.gamma(
                Plane::Vertical,
                o.clearance_m,
                o.d_rel_rate_mps,
                o.theta_obs_vertical_rad,
                o.phi_obs_vertical_rad,
            ),
        }
    }

    /// alpha, beta and every gamma_i for `situation`.
    pub fn magnitudes(&self, situation: &Situation<'_>) -> Magnitudes {
        let (alpha, beta) = self.track_magnitudes(situation.track);
        let mut gamma = [PlaneMagnitude::ZERO; MAX_OBSTACLES];
        for (slot, obstacle) in gamma.iter_mut().zip(situation.obstacles) {
            *slot = self.obstacle_magnitude(obstacle);
        }
        Magnitudes { alpha, beta, gamma }
    }
}

fn as_rules<'a, const N: usize>(table: &'a [([&'static str; N], &'static str)]) -> Vec<Rule<'a>> {
    table
        .iter()
        .map(|(premise, conclusion)| Rule {
            premise: premise.as_slice(),
            conclusion,
        })
        .collect()
}
