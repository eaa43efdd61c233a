//! Helpers shared by the planner's integration tests.
#![allow(dead_code)]

use auv_planner::{wrap_angle, ObstacleInput, PlannerConfig, VehicleInput};
use nalgebra::Vector3;

/// Tolerance for computed lengths and unit vectors.
pub const TOL: f64 = 1e-9;

pub fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

pub fn vehicle(
    position: [f64; 3],
    velocity: [f64; 3],
    yaw_rad: f64,
    pitch_rad: f64,
) -> VehicleInput {
    VehicleInput {
        position_m: Vector3::from(position),
        velocity_mps: Vector3::from(velocity),
        yaw_rad,
        pitch_rad,
    }
}

pub fn obstacle(id: u32, position: [f64; 3], velocity: [f64; 3], radius_m: f64) -> ObstacleInput {
    ObstacleInput {
        id,
        position_m: Vector3::from(position),
        velocity_mps: Vector3::from(velocity),
        radius_m,
        velocity_std_mps: 0.0,
    }
}

/// The default configuration with the paper's planner alone (no extension layer): what these
/// tests check is the paper's method.
pub fn paper_config() -> PlannerConfig {
    PlannerConfig {
        extensions: auv_planner::ExtensionsConfig::paper(),
        ..PlannerConfig::default()
    }
}

/// The paper's planner on other waypoints.
pub fn config_with(waypoints_m: &[[f64; 3]]) -> PlannerConfig {
    PlannerConfig {
        waypoints_m: waypoints_m.to_vec(),
        ..paper_config()
    }
}

pub fn assert_close(case: &str, what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{case}: {what} = {got}, want {want} (tol {tol})"
    );
}

pub fn assert_angle(case: &str, what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        wrap_angle(got - want).abs() <= tol,
        "{case}: {what} = {got} rad, want {want} rad (tol {tol})"
    );
}

pub fn assert_vec(case: &str, what: &str, got: &Vector3<f64>, want: &Vector3<f64>, tol: f64) {
    assert!(
        (got - want).norm() <= tol,
        "{case}: {what} = {got:?}, want {want:?} (tol {tol})"
    );
}
