//! Heading and pitch commands from the resultant: every octant and axis (NED signs), the pitch
//! clamp, the degenerate resultants.

mod common;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use auv_planner::command_from_resultant;
use common::*;
use nalgebra::Vector3;

struct CommandCase {
    name: &'static str,
    resultant: Vector3<f64>,
    heading: f64,
    pitch: f64,
    heading_held: bool,
    pitch_held: bool,
    pitch_limited: bool,
}

const MAX_PITCH_RAD: f64 = FRAC_PI_4;
const PREVIOUS_HEADING_RAD: f64 = 1.0;
const PREVIOUS_PITCH_RAD: f64 = 0.2;

fn check_command(case: &CommandCase) {
    let name = case.name;
    let c = command_from_resultant(
        &case.resultant,
        PREVIOUS_HEADING_RAD,
        PREVIOUS_PITCH_RAD,
        MAX_PITCH_RAD,
    );
    assert_angle(name, "heading", c.heading_cmd_rad, case.heading, 1e-12);
    assert_close(name, "pitch", c.pitch_cmd_rad, case.pitch, 1e-12);
    assert_eq!(c.heading_held, case.heading_held, "{name}: heading_held");
    assert_eq!(c.pitch_held, case.pitch_held, "{name}: pitch_held");
    assert_eq!(c.pitch_limited, case.pitch_limited, "{name}: pitch_limited");
    assert!(
        c.heading_cmd_rad > -PI && c.heading_cmd_rad <= PI,
        "{name}: heading out of range"
    );
}

fn plain(name: &'static str, resultant: Vector3<f64>, heading: f64, pitch: f64) -> CommandCase {
    CommandCase {
        name,
        resultant,
        heading,
        pitch,
        heading_held: false,
        pitch_held: false,
        pitch_limited: false,
    }
}

#[test]
fn commands_follow_ned_signs_in_every_octant() {
    // |(1, 1)| = sqrt 2, so a unit vertical component gives atan(1/sqrt 2) = 35.26 deg.
    let dive = -(1.0f64 / 2f64.sqrt()).atan();
    let climb = -dive;
    let cases = [
        plain("N E down", v3(1.0, 1.0, 1.0), FRAC_PI_4, dive),
        plain("N E up", v3(1.0, 1.0, -1.0), FRAC_PI_4, climb),
        plain("N W down", v3(1.0, -1.0, 1.0), -FRAC_PI_4, dive),
        plain("N W up", v3(1.0, -1.0, -1.0), -FRAC_PI_4, climb),
        plain("S E down", v3(-1.0, 1.0, 1.0), 3.0 * FRAC_PI_4, dive),
        plain("S E up", v3(-1.0, 1.0, -1.0), 3.0 * FRAC_PI_4, climb),
        plain("S W down", v3(-1.0, -1.0, 1.0), -3.0 * FRAC_PI_4, dive),
        plain("S W up", v3(-1.0, -1.0, -1.0), -3.0 * FRAC_PI_4, climb),
        plain("north, level", v3(2.0, 0.0, 0.0), 0.0, 0.0),
        plain("east, level", v3(0.0, 2.0, 0.0), FRAC_PI_2, 0.0),
        plain("south, level", v3(-2.0, 0.0, 0.0), PI, 0.0),
        plain("west, level", v3(0.0, -2.0, 0.0), -FRAC_PI_2, 0.0),
        plain(
            "north, gentle climb",
            v3(1.0, 0.0, -0.5),
            0.0,
            0.5f64.atan(),
        ),
        CommandCase {
            name: "steep climb clamped",
            resultant: v3(0.1, 0.0, -1.0),
            heading: 0.0,
            pitch: MAX_PITCH_RAD,
            heading_held: false,
            pitch_held: false,
            pitch_limited: true,
        },
        CommandCase {
            name: "steep dive clamped",
            resultant: v3(0.0, -0.1, 1.0),
            heading: -FRAC_PI_2,
            pitch: -MAX_PITCH_RAD,
            heading_held: false,
            pitch_held: false,
            pitch_limited: true,
        },
        CommandCase {
            name: "zero resultant: previous heading and pitch",
            resultant: Vector3::zeros(),
            heading: PREVIOUS_HEADING_RAD,
            pitch: PREVIOUS_PITCH_RAD,
            heading_held: true,
            pitch_held: true,
            pitch_limited: false,
        },
        CommandCase {
            name: "straight up: previous heading, full climb",
            resultant: v3(0.0, 0.0, -1.0),
            heading: PREVIOUS_HEADING_RAD,
            pitch: MAX_PITCH_RAD,
            heading_held: true,
            pitch_held: false,
            pitch_limited: true,
        },
        CommandCase {
            name: "not finite: previous heading and pitch",
            resultant: v3(f64::NAN, 1.0, 0.0),
            heading: PREVIOUS_HEADING_RAD,
            pitch: PREVIOUS_PITCH_RAD,
            heading_held: true,
            pitch_held: true,
            pitch_limited: false,
        },
    ];
    for case in &cases {
        check_command(case);
    }
}
