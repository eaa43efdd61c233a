//! The samples the plant process publishes, built from its state.

use crate::{VehicleState, World};
use ipc_types::{Header, NavState, Obstacle, ObstacleTruth, MAX_OBSTACLES};

/// The navigation sample of `header`'s cycle.
pub fn nav_sample(header: Header, s: &VehicleState) -> NavState {
    NavState {
        header,
        position_m: s.position_m.into(),
        euler_rad: s.euler_rad.into(),
        velocity_body_mps: s.velocity_body_mps.into(),
        velocity_ned_mps: s.velocity_ned_mps().into(),
        rates_body_radps: s.rates_body_radps.into(),
        rudder_rad: s.rudder_rad,
        stern_rad: s.stern_rad,
        propeller_radps: s.propeller_radps,
    }
}

/// The obstacle truth of `header`'s cycle: the world's first [`MAX_OBSTACLES`] spheres.
pub fn truth_sample(header: Header, world: &World) -> ObstacleTruth {
    let mut truth = ObstacleTruth {
        header,
        count: world.obstacles().len().min(MAX_OBSTACLES) as u32,
        ..ObstacleTruth::default()
    };
    for (slot, o) in truth.obstacles.iter_mut().zip(world.obstacles()) {
        *slot = Obstacle {
            id: o.id,
            position_m: o.position_m.into(),
            velocity_mps: o.velocity_mps.into(),
            radius_m: o.radius_m,
            ..Obstacle::default()
        };
    }
    truth
}
