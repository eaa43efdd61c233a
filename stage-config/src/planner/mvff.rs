//! The MVFF's configuration: per-plane scaling factors and the term sets, all data.
//!
//! ```toml
//! [planner.algorithm]
//! kind = "mvff"
//!
//! [planner.algorithm.horizontal]      # omitted: PlaneScaling::horizontal_default()
//! d_alpha_m = 150.0
//! v_alpha_mps = 3.0
//! e_beta_m = 80.0
//! de_beta_mps = 2.25
//! d_rel_m = 20.0
//! dd_rel_mps = 2.5
//! alpha_gain = 1.0
//! beta_gain = 0.5
//! gamma_gain = 4.0
//!
//! [planner.algorithm.vertical]        # omitted: PlaneScaling::vertical_default()
//! # ... the same keys (defaults: as horizontal, gamma_gain = 5.5)
//!
//! [planner.algorithm.terms]           # each omitted set: TermSets::default()
//! d_alpha = [
//!     { name = "Z", shape = "left_shoulder", points = [0.0, 0.5] },
//!     { name = "S", shape = "triangle", points = [0.0, 0.5, 1.0] },
//!     { name = "B", shape = "right_shoulder", points = [0.5, 1.0] },
//! ]
//! ```
//!
//! A table that is given must be complete (every key of a plane, every term of a set); a
//! table that is left out takes its default. Unknown keys are refused.

use serde::{Deserialize, Serialize};

use super::rules;
use super::terms::{check_input_set, check_names, check_output_set, used_names, Shape, TermConfig};
use super::PlannerConfigError;

/// The scaling of one plane of control (the paper: "identical term set and fuzzy rule in
/// horizontal plane control and vertical plane control ... a different scaling factor").
///
/// Input factors divide a physical quantity into the variable's normalised universe (values
/// beyond it count as its end); gains multiply the defuzzified output, which the default
/// output sets keep in [0, 1]. Only the direction of the resultant is used, so the gains act
/// through their ratios.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneScaling {
    /// Distance from the track that is fully "B" for d_alpha: d_alpha = distance / this,
    /// universe [0, 1], m.
    pub d_alpha_m: f64,
    /// Speed across the track that is fully "B" for v_alpha: v_alpha = |distance rate| /
    /// this, universe [0, 1], m/s.
    pub v_alpha_mps: f64,
    /// Signed offset from the track that is fully "P" (or "N"): e_beta = offset / this,
    /// universe [-1, 1], m.
    pub e_beta_m: f64,
    /// Rate of the offset that is fully "P" (or "N"): Delta e_beta = rate / this, universe
    /// [-1, 1], m/s.
    pub de_beta_mps: f64,
    /// Clearance (centre distance minus the obstacle's and the vehicle's radii) that is fully
    /// "Far": d_rel = clearance / this, universe [0, 1] (0: the circles touch), m.
    pub d_rel_m: f64,
    /// Range rate that is fully "P" (or, closing, "N"): Delta d_rel = rate / this, universe
    /// [-1, 1], m/s.
    pub dd_rel_mps: f64,
    /// alpha = this * the defuzzified alpha.
    pub alpha_gain: f64,
    /// beta = this * the defuzzified beta.
    pub beta_gain: f64,
    /// gamma_i = this * the defuzzified gamma_i.
    pub gamma_gain: f64,
}

// The paper's surge speed (the yardstick of every speed scale), obstacle sphere, vehicle
// circle and the default avoidance onset (see `PlannerConfig::default`).
use auv_vocabulary::paper::{
    AVOIDANCE_ONSET_M, OBSTACLE_RADIUS_M, SURGE_SPEED_MPS as VEHICLE_SPEED_MPS, VEHICLE_RADIUS_M,
};

/// d_alpha fully "B" at the avoidance onset's distance: a detour around an obstacle stays
/// inside its avoidance sphere, so alpha never falls to "Z" during one, m.
const D_ALPHA_M: f64 = AVOIDANCE_ONSET_M;
/// e_beta fully "P" at the paper's collision distance (sphere + circle): the offset that
/// passing an obstacle on the track takes, m.
const E_BETA_M: f64 = OBSTACLE_RADIUS_M + VEHICLE_RADIUS_M;
/// Share of the vehicle's speed at which a return to the track counts as fully "N".
const RETURN_SPEED_SHARE: f64 = 0.75;
/// Closing speed that is fully "N": a static obstacle closes at 3 m/s x cos(bearing), so
/// 2.5 m/s is fully closing within 34 deg of the bow, m/s.
const DD_REL_MPS: f64 = 2.5;
/// alpha's gain: the unit of the other gains.
const ALPHA_GAIN: f64 = 1.0;
/// beta's gain (see [`PlaneScaling::horizontal_default`]).
const BETA_GAIN: f64 = 0.5;
/// gamma's gain in the horizontal plane.
const GAMMA_GAIN_HORIZONTAL: f64 = 4.0;
/// gamma's gain in the vertical plane.
const GAMMA_GAIN_VERTICAL: f64 = 5.5;

impl PlaneScaling {
    /// The horizontal plane (heading), from the vehicle and the paper's scenario, then tuned
    /// on the real stack against the paper's Figs. 16 and 17:
    ///
    /// * `d_alpha_m = 150` (the default avoidance onset): alpha is "B" on the track and falls
    ///   slowly with the distance; an avoidance detour (80 to 110 m off the track) still
    ///   leaves alpha between "S" and "B". With a short scale (30 m was the first choice)
    ///   alpha is "Z" during every detour, nothing drives the vehicle along, and
    ///   `R = beta e_p + gamma e_r` makes it circle in front of the obstacle.
    /// * `v_alpha_mps = 3`: the vehicle's whole speed is the fastest it can cross the track.
    /// * `e_beta_m = 80` (the paper's collision distance, 60 m sphere + 20 m circle) and
    ///   `beta_gain = 0.5`: near the track beta grows by about `beta_gain / (2 e_beta_m)`
    ///   per metre of offset. That must stay below the lateral push of an obstacle lying on
    ///   the track ahead (gamma y / d_rel per metre, about alpha / 120 m where gamma balances
    ///   alpha): with a stiffer pull back to the track (1/60 per metre or more) the vehicle
    ///   stays on the obstacle's line and orbits in front of it (observed for every
    ///   `beta_gain / e_beta_m` above about 1/60). Far from the track beta is "S" to "B"
    ///   (0.25 to 0.5 against alpha's 1/3 to 2/3): the vehicle heads back at 25 to 55 deg.
    /// * `de_beta_mps = 2.25` (three quarters of the speed): beta's rules give Z on the line
    ///   `e_beta = -Delta e_beta`, i.e. once the vehicle closes on the track at
    ///   `offset * de_beta_mps / e_beta_m` (at most `de_beta_mps` when far): a return at up
    ///   to 2.25 m/s (about 50 deg to the track), and a time constant of 36 s near it. A
    ///   slower scale (1 m/s) made returns from 100 m off take two minutes.
    /// * `d_rel_m = 20` (the vehicle circle): "Near" within one vehicle circle of clearance,
    ///   "Far" beyond. Far from the obstacle only the "Far" tables act, whose static-obstacle
    ///   rows repel (M) only when it lies within about 45 deg of the bow: a narrow cone that
    ///   turns the vehicle just enough to clear it; the "Near" tables (M to VB all along the
    ///   sides) keep it off while it passes.
    /// * `dd_rel_mps = 2.5`: a static obstacle closes at 3 m/s x cos(bearing), so it is fully
    ///   "N" (closing) within 34 deg of the bow.
    /// * `alpha_gain = 1`, `gamma_gain = 4`: a "Far" obstacle dead ahead (M) outweighs alpha
    ///   and track keeping (0.5 x 4 = 2 against 1 + 0.5): with an obstacle on the track the
    ///   forces are collinear and only a repulsion stronger than the attraction turns the
    ///   vehicle, to the side its offset from the obstacle's line gives. Once the obstacle is
    ///   abeam and receding gamma falls to "S" and "Z", and alpha and beta take the vehicle
    ///   back, which plain VFF (gamma constant in the sphere) cannot.
    ///
    /// The Fig. 16 encounter (a static obstacle dead ahead on the track) is sensitive: each
    /// factor moved by 10 % either way kept the clearance between 21.5 and 23.3 m and the
    /// cross-track RMS outside avoidance between 29.8 and 36.2 m (VFF: 96 m), and Fig. 17
    /// clear (both clearances above 21 m) and back on the track.
    pub fn horizontal_default() -> PlaneScaling {
        PlaneScaling {
            d_alpha_m: D_ALPHA_M,
            v_alpha_mps: VEHICLE_SPEED_MPS,
            e_beta_m: E_BETA_M,
            de_beta_mps: RETURN_SPEED_SHARE * VEHICLE_SPEED_MPS,
            d_rel_m: VEHICLE_RADIUS_M,
            dd_rel_mps: DD_REL_MPS,
            alpha_gain: ALPHA_GAIN,
            beta_gain: BETA_GAIN,
            gamma_gain: GAMMA_GAIN_HORIZONTAL,
        }
    }

    /// The vertical plane (pitch): the horizontal factors with `gamma_gain = 5.5`. The paper
    /// gives each plane its own scaling but not the numbers. alpha, beta and the input
    /// scales are the same as horizontally: alpha is inferred from the 3D distance to the
    /// track and must be equal in both planes to keep F_a on e_a, and nothing in the
    /// vehicle argues for another distance or speed scale. gamma's vertical gain is larger
    /// because gamma_v scales only the z part of e_r, which is small for obstacles near the
    /// vehicle's depth, and because on the paper's diving track a climbing component is what
    /// moves the vehicle off an obstacle's line first. Tuned on the paper's scenarios: 5.0 to
    /// 6.0 all work; much more lifts the vehicle above the diving track, from where the 45 deg
    /// pitch limit allows a return at only 10 deg to it.
    pub fn vertical_default() -> PlaneScaling {
        PlaneScaling {
            gamma_gain: GAMMA_GAIN_VERTICAL,
            ..PlaneScaling::horizontal_default()
        }
    }

    /// The keys and values, for validation: (key, value).
    pub fn entries(&self) -> [(&'static str, f64); 9] {
        [
            ("d_alpha_m", self.d_alpha_m),
            ("v_alpha_mps", self.v_alpha_mps),
            ("e_beta_m", self.e_beta_m),
            ("de_beta_mps", self.de_beta_mps),
            ("d_rel_m", self.d_rel_m),
            ("dd_rel_mps", self.dd_rel_mps),
            ("alpha_gain", self.alpha_gain),
            ("beta_gain", self.beta_gain),
            ("gamma_gain", self.gamma_gain),
        ]
    }
}

/// The term sets of the eleven linguistic variables (the paper's Figs. 3 to 14, which the
/// text does not reproduce), in normalised units. The same sets serve both planes.
///
/// Each set must use exactly the paper's term names (those of the rule tables, see
/// [`rules`]), in any order.
///
/// # Defaults, and why
///
/// Input sets are evenly spaced over their universe, with shoulders at the ends, so that at
/// any value at most two neighbouring terms hold, their degrees add up to 1, and beyond the
/// universe the end term holds fully:
///
/// * `d_alpha` {Z, S, B} and `v_alpha` {S, M, B} over [0, 1]: peaks at 0, 0.5, 1.
/// * `e_beta` and `de_beta` {N, Z, P} over [-1, 1]: peaks at -1, 0, 1.
/// * `d_rel` {Near, Far} over [0, 1] and `dd_rel` {N, P} over [-1, 1]: two shoulders
///   crossing at the middle (0.5 clearance; range rate 0, i.e. passing abeam).
/// * `theta_obs` {LB, LS, LF, F, RF, RS, RB} over [-1, 1] (bearing / pi): F at 0 (ahead),
///   LF/RF at -+0.25 (45 deg), LS/RS at -+0.5 (abeam), LB/RB at -+1 (astern). The paper
///   divides "the front half of the space ... more precisely than the rear half", and its
///   names say side and back: evenly spaced over the front half, one term each side for the
///   rear. LB and RB meet astern, where both columns of every table agree.
/// * `phi_obs` {LB, LS, F, RS, RB} over [-1, 1] (direction / pi): evenly spaced, F at 0
///   (moving the vehicle's way), LS/RS abeam, LB/RB astern (coming at the vehicle's bow).
///
/// Output sets are evenly spaced **whole** triangles (the outer ones reaching one spacing
/// beyond their peaks), so that the centroid of a term alone is its peak:
///
/// * `beta` {Z, S, B} peaks at 0, 0.5, 1 and `gamma` {Z, S, M, B, VB} at 0, 0.25, ..., 1:
///   "Z" defuzzifies to exactly 0 (no track pull on the track, no repulsion from a receding
///   obstacle) and the top term to exactly 1. (Clipping the outer triangles at 0 and 1, as a
///   [0, 1] universe would, makes "Z" defuzzify to 1/6: a permanent pull toward the track
///   that flips side at every crossing, and a push from every obstacle in the sphere.)
/// * `alpha` {Z, S, B} peaks at 1/3, 2/3, 1: evenly spaced on (0, 1], "Z" one spacing above
///   zero. The paper: "if d_alpha is big then alpha is *small*". alpha is the only force
///   along the track; at zero, far from the track (and during every avoidance detour), the
///   resultant `beta e_p + gamma e_r` has nothing driving the vehicle on and it circled in
///   front of the obstacle on the real stack.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TermSets {
    /// d_alpha, distance from the track, [0, 1]: {Z, S, B}.
    pub d_alpha: Vec<TermConfig>,
    /// v_alpha, speed across the track, [0, 1]: {S, M, B}.
    pub v_alpha: Vec<TermConfig>,
    /// alpha (output): {Z, S, B}.
    pub alpha: Vec<TermConfig>,
    /// e_beta, signed offset from the track, [-1, 1]: {N, Z, P}.
    pub e_beta: Vec<TermConfig>,
    /// Delta e_beta, its rate, [-1, 1]: {N, Z, P}.
    pub de_beta: Vec<TermConfig>,
    /// beta (output): {Z, S, B}.
    pub beta: Vec<TermConfig>,
    /// d_rel, clearance to the obstacle, [0, 1]: {Near, Far}.
    pub d_rel: Vec<TermConfig>,
    /// Delta d_rel, range rate, [-1, 1]: {N, P}.
    pub dd_rel: Vec<TermConfig>,
    /// theta_obs, bearing of the obstacle / pi, [-1, 1]: {LB, LS, LF, F, RF, RS, RB}.
    pub theta_obs: Vec<TermConfig>,
    /// phi_obs, direction of the obstacle's relative motion / pi, [-1, 1]:
    /// {LB, LS, F, RS, RB}.
    pub phi_obs: Vec<TermConfig>,
    /// gamma (output): {Z, S, M, B, VB}.
    pub gamma: Vec<TermConfig>,
}

/// Evenly spaced terms over `[lo, hi]`: shoulders at both ends, triangles between.
pub fn evenly_spaced_input(names: &[&str], lo: f64, hi: f64) -> Vec<TermConfig> {
    let peaks: Vec<f64> = spaced(names.len(), lo, hi);
    input_terms(names, &peaks)
}

/// Input terms peaking at `peaks` (increasing): a left shoulder at the first, a right
/// shoulder at the last, triangles between, each falling to zero at its neighbours' peaks.
pub fn input_terms(names: &[&str], peaks: &[f64]) -> Vec<TermConfig> {
    let last = names.len().saturating_sub(1);
    names
        .iter()
        .zip(peaks)
        .enumerate()
        .map(|(i, (name, &peak))| {
            if i == 0 {
                TermConfig::new(name, Shape::LeftShoulder, &[peak, peaks[1]])
            } else if i == last {
                TermConfig::new(name, Shape::RightShoulder, &[peaks[i - 1], peak])
            } else {
                TermConfig::new(name, Shape::Triangle, &[peaks[i - 1], peak, peaks[i + 1]])
            }
        })
        .collect()
}

/// Evenly spaced whole triangles with their peaks on `[lo, hi]`, the outer ones reaching one
/// spacing beyond it.
pub fn evenly_spaced_output(names: &[&str], lo: f64, hi: f64) -> Vec<TermConfig> {
    let peaks = spaced(names.len(), lo, hi);
    let step = (hi - lo) / (names.len().saturating_sub(1).max(1)) as f64;
    names
        .iter()
        .zip(&peaks)
        .map(|(name, &peak)| {
            TermConfig::new(name, Shape::Triangle, &[peak - step, peak, peak + step])
        })
        .collect()
}

fn spaced(count: usize, lo: f64, hi: f64) -> Vec<f64> {
    let intervals = count.saturating_sub(1).max(1) as f64;
    (0..count)
        .map(|i| lo + (hi - lo) * i as f64 / intervals)
        .collect()
}

/// The normalised universes of the input variables.
pub mod universe {
    /// Magnitudes: d_alpha, v_alpha, d_rel.
    pub const UNSIGNED: (f64, f64) = (0.0, 1.0);
    /// Signed quantities and angles / pi: e_beta, Delta e_beta, Delta d_rel, theta_obs,
    /// phi_obs.
    pub const SIGNED: (f64, f64) = (-1.0, 1.0);
}

/// alpha's terms {Z, S, B}: whole triangles peaking at 1/3, 2/3 and 1, evenly spaced on
/// (0, 1] with "Z" one spacing above zero (see [`TermSets`]).
const ALPHA_POINTS: [[f64; 3]; 3] = [
    [0.0, 1.0 / 3.0, 2.0 / 3.0],
    [1.0 / 3.0, 2.0 / 3.0, 1.0],
    [2.0 / 3.0, 1.0, 4.0 / 3.0],
];

/// theta_obs peaks, in units of pi: astern, abeam, 45 deg, ahead (see [`TermSets`]).
const THETA_PEAKS: [f64; 7] = [-1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0];

impl Default for TermSets {
    fn default() -> Self {
        use rules::*;
        let (u0, u1) = universe::UNSIGNED;
        let (s0, s1) = universe::SIGNED;
        TermSets {
            d_alpha: evenly_spaced_input(&D_ALPHA_TERMS, u0, u1),
            v_alpha: evenly_spaced_input(&V_ALPHA_TERMS, u0, u1),
            alpha: ALPHA_TERMS
                .iter()
                .zip(&ALPHA_POINTS)
                .map(|(name, points)| TermConfig::new(name, Shape::Triangle, points))
                .collect(),
            e_beta: evenly_spaced_input(&E_BETA_TERMS, s0, s1),
            de_beta: evenly_spaced_input(&DE_BETA_TERMS, s0, s1),
            beta: evenly_spaced_output(&BETA_TERMS, u0, u1),
            d_rel: evenly_spaced_input(&D_REL_TERMS, u0, u1),
            dd_rel: evenly_spaced_input(&DD_REL_TERMS, s0, s1),
            theta_obs: input_terms(&THETA_OBS_TERMS, &THETA_PEAKS),
            phi_obs: evenly_spaced_input(&PHI_OBS_TERMS, s0, s1),
            gamma: evenly_spaced_output(&GAMMA_TERMS, u0, u1),
        }
    }
}

/// The fuzzy MVFF of the paper (Eqs. 2 and 3 with alpha, beta and gamma from Tables I to
/// III). See `auv_planner::mvff` for the inputs and the choices made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MvffConfig {
    /// Scaling of the horizontal plane (heading: the x and y parts of the forces).
    #[serde(default = "PlaneScaling::horizontal_default")]
    pub horizontal: PlaneScaling,
    /// Scaling of the vertical plane (pitch: the z part of the forces).
    #[serde(default = "PlaneScaling::vertical_default")]
    pub vertical: PlaneScaling,
    /// The term sets, shared by both planes.
    #[serde(default)]
    pub terms: TermSets,
}

impl Default for MvffConfig {
    fn default() -> Self {
        MvffConfig {
            horizontal: PlaneScaling::horizontal_default(),
            vertical: PlaneScaling::vertical_default(),
            terms: TermSets::default(),
        }
    }
}

/// Requirement text for the scaling factors.
const POSITIVE: &str = "finite and > 0";
/// Key prefix of the algorithm's settings in the planner section.
pub const PREFIX: &str = "algorithm";

/// The key of the term set `name` in errors (`algorithm.terms.d_alpha`).
pub fn term_set_key(name: &str) -> String {
    format!("{PREFIX}.terms.{name}")
}

impl MvffConfig {
    /// Checks every value: every scaling factor finite and positive; every term with the right
    /// number of finite, non-decreasing points; input sets covering their universes; output
    /// terms bounded; each set with exactly the term names the paper's rules use. The first
    /// problem found is returned, system by system (alpha, beta, gamma).
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        check_scaling("horizontal", &self.horizontal)?;
        check_scaling("vertical", &self.vertical)?;
        let t = &self.terms;
        let (unsigned, signed) = (universe::UNSIGNED, universe::SIGNED);
        check_system(
            &[
                ("d_alpha", &t.d_alpha, unsigned),
                ("v_alpha", &t.v_alpha, unsigned),
            ],
            ("alpha", &t.alpha),
            &rules::alpha_rules(),
        )?;
        check_system(
            &[
                ("e_beta", &t.e_beta, signed),
                ("de_beta", &t.de_beta, signed),
            ],
            ("beta", &t.beta),
            &rules::beta_rules(),
        )?;
        check_system(
            &[
                ("d_rel", &t.d_rel, unsigned),
                ("dd_rel", &t.dd_rel, signed),
                ("theta_obs", &t.theta_obs, signed),
                ("phi_obs", &t.phi_obs, signed),
            ],
            ("gamma", &t.gamma),
            &rules::gamma_rules(),
        )
    }
}

fn check_scaling(plane: &str, scaling: &PlaneScaling) -> Result<(), PlannerConfigError> {
    for (key, value) in scaling.entries() {
        let key = format!("{PREFIX}.{plane}.{key}");
        if auv_vocabulary::check::positive(&key, value).is_err() {
            return Err(PlannerConfigError::InvalidSetting {
                key,
                value,
                requirement: POSITIVE,
            });
        }
    }
    Ok(())
}

/// One system's term sets (`inputs`: name, terms and universe; `output`: name and terms)
/// against its rule table.
fn check_system<const N: usize>(
    inputs: &[(&str, &Vec<TermConfig>, (f64, f64))],
    (output, output_terms): (&str, &Vec<TermConfig>),
    table: &[([&'static str; N], &'static str)],
) -> Result<(), PlannerConfigError> {
    for (name, terms, (lo, hi)) in inputs {
        check_input_set(&term_set_key(name), terms, *lo, *hi)?;
    }
    check_output_set(&term_set_key(output), output_terms)?;
    let table: Vec<(&[&str], &str)> = table.iter().map(|(p, c)| (&p[..], *c)).collect();
    let names =
        |terms: &[TermConfig]| -> Vec<String> { terms.iter().map(|t| t.name.clone()).collect() };
    for (position, (name, terms, _)) in inputs.iter().enumerate() {
        let names = names(terms);
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        check_names(
            &term_set_key(name),
            &names,
            &used_names(&table, Some(position)),
        )?;
    }
    let out_names = names(output_terms);
    let out_names: Vec<&str> = out_names.iter().map(String::as_str).collect();
    check_names(&term_set_key(output), &out_names, &used_names(&table, None))?;
    Ok(())
}
