//! The crate's tests, one file per area, each driven by its own `check(...)` helper.

mod bad_data;
mod filter;
mod sonar;
mod tracker;

use crate::{RealisticConfig, TruthObstacle};
use nalgebra::Vector3;

/// The default realistic configuration changed by `edit`.
fn realistic(edit: impl FnOnce(&mut RealisticConfig)) -> RealisticConfig {
    let mut c = RealisticConfig::default();
    edit(&mut c);
    c
}

/// A sphere of `radius_m` at `position_m` moving at `velocity_mps`.
fn obstacle(id: u32, position_m: [f64; 3], velocity_mps: [f64; 3], radius_m: f64) -> TruthObstacle {
    TruthObstacle {
        id,
        position_m: Vector3::from(position_m),
        velocity_mps: Vector3::from(velocity_mps),
        radius_m,
    }
}

/// `o` moved on to time `t_s` from its position at time 0.
fn at_time(o: &TruthObstacle, t_s: f64) -> TruthObstacle {
    TruthObstacle {
        position_m: o.position_m + o.velocity_mps * t_s,
        ..*o
    }
}
