//! Every sample's [`Topic`]: its name, publisher, readers, history and how a fault spoils it.

use crate::*;

use ProcessKind::{Autopilot, Logger, Planner, Plant, Sonar, Supervisor};

macro_rules! topic {
    ($ty:ty, $name:literal, $publisher:expr, [$($sub:expr),*], |$s:ident, $how:ident| $corrupt:block) => {
        topic!($ty, $name, $publisher, [$($sub),*], 1, true, |$s, $how| $corrupt);
    };
    ($ty:ty, $name:literal, $publisher:expr, [$($sub:expr),*], $history:expr, $per_cycle:expr, |$s:ident, $how:ident| $corrupt:block) => {
        impl Topic for $ty {
            const NAME: &'static str = $name;
            const HISTORY: usize = $history;
            const ONE_PER_CYCLE: bool = $per_cycle;
            const PUBLISHER: Publisher = $publisher;
            const SUBSCRIBERS: &'static [ProcessKind] = &[$($sub),*];
            fn header(&self) -> &Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut Header {
                &mut self.header
            }
            fn corrupt(&mut self, how: Corruption) {
                let ($s, $how) = (self, how);
                $corrupt
            }
        }
    };
}

/// A value no angle of this vehicle can have, rad: what an out-of-range corruption writes.
const OUT_OF_RANGE_ANGLE_RAD: f64 = 10.0;

impl Corruption {
    fn angle(self) -> f64 {
        match self {
            Corruption::Nan => f64::NAN,
            Corruption::OutOfRange => OUT_OF_RANGE_ANGLE_RAD,
        }
    }
}

topic!(
    NavState,
    "auv/nav_state",
    Publisher::One(Plant),
    [Sonar, Planner, Autopilot, Logger, Supervisor],
    |s, how| {
        s.position_m[0] = match how {
            Corruption::Nan => f64::NAN,
            Corruption::OutOfRange => f64::INFINITY,
        }
    }
);
topic!(
    ObstacleTruth,
    "auv/obstacle_truth",
    Publisher::One(Plant),
    [Sonar, Logger, Supervisor],
    |s, how| {
        match how {
            Corruption::Nan => {
                s.obstacles[0].position_m[0] = f64::NAN;
                s.count = s.count.max(1);
            }
            Corruption::OutOfRange => s.count = MAX_OBSTACLES as u32 + 1,
        }
    }
);
topic!(
    ObstacleTracks,
    "auv/obstacle_tracks",
    Publisher::One(Sonar),
    [Planner, Logger, Supervisor],
    |s, how| {
        match how {
            Corruption::Nan => {
                s.tracks[0].position_m[0] = f64::NAN;
                s.count = s.count.max(1);
            }
            Corruption::OutOfRange => s.count = MAX_OBSTACLES as u32 + 1,
        }
    }
);
topic!(
    Guidance,
    "auv/guidance",
    Publisher::One(Planner),
    [Autopilot, Logger, Supervisor],
    |s, how| { s.pitch_cmd_rad = how.angle() }
);
topic!(
    FinCommand,
    "auv/fin_command",
    Publisher::One(Autopilot),
    [Plant, Logger, Supervisor],
    |s, how| { s.rudder_cmd_rad = how.angle() }
);
topic!(
    Actuators,
    "auv/actuators",
    Publisher::One(Plant),
    [Logger],
    |s, how| { s.rudder_rad = how.angle() }
);
topic!(
    SupervisorEvent,
    "auv/supervisor_event",
    Publisher::One(Supervisor),
    [Logger],
    // A restarted logger still records the events of its predecessor's death.
    16,
    false,
    |s, how| { s.value = how.angle() }
);
topic!(
    RunControl,
    "auv/run_control",
    Publisher::One(Supervisor),
    [Plant, Sonar, Planner, Autopilot, Logger],
    1,
    false,
    |s, _how| { s.header.sim_time_s = f64::NAN }
);

/// Every child publishes its own timing; the logger and the supervisor read all of them, and
/// the process downstream of each reads its producer's (a dropped output is announced there).
impl Topic for StageTiming {
    const NAME: &'static str = "auv/stage_timing";
    const PUBLISHER: Publisher = Publisher::EachChild;
    const SUBSCRIBERS: &'static [ProcessKind] =
        &[Logger, Supervisor, Plant, Sonar, Planner, Autopilot];
    fn header(&self) -> &Header {
        &self.header
    }
    fn header_mut(&mut self) -> &mut Header {
        &mut self.header
    }
    fn subscribers_of(publisher: ProcessKind) -> Vec<ProcessKind> {
        let mut readers = vec![Logger, Supervisor];
        readers.extend(publisher.downstream());
        readers.retain(|p| *p != publisher);
        readers
    }
    fn corrupt(&mut self, _how: Corruption) {
        self.header.sim_time_s = f64::NAN;
    }
}
