//! Which clock a log's times are on: [`LogClock`] is what the logger is told, [`TimeBase`] how
//! it turns a sample's header into the MCAP log time, and what the file's metadata says of it.

use ipc_types::Header;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The name of the metadata record that states the log's time base.
pub use auv_vocabulary::log_metadata::TIME as TIME_METADATA;

/// The clock of a log's times, as the launch file's clock mode chooses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogClock {
    /// Simulation time since the start of the mission (lockstep: it runs ahead of the wall
    /// clock, so wall time would squeeze the run into a fraction of its length).
    #[default]
    Simulation,
    /// Wall-clock time, ns since the UNIX epoch (real time: the log lines up with the vehicle's
    /// other recordings).
    Wall,
}

/// How a sample's header becomes its log time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeBase {
    /// The sample's simulation time, ns.
    Simulation,
    /// The wall-clock time of the sample's publish: its `publish_ns` (CLOCK_MONOTONIC) plus
    /// the offset of CLOCK_REALTIME over CLOCK_MONOTONIC, measured once when the logger starts
    /// so that the times of one file never jump with a clock step.
    Wall {
        /// CLOCK_REALTIME minus CLOCK_MONOTONIC, ns.
        realtime_minus_monotonic_ns: i64,
    },
}

impl TimeBase {
    /// The log time of a sample with `header`, ns.
    pub fn log_time_ns(&self, header: &Header) -> u64 {
        match *self {
            TimeBase::Simulation => (header.sim_time_s * 1e9).round().max(0.0) as u64,
            TimeBase::Wall {
                realtime_minus_monotonic_ns,
            } => (i128::from(header.publish_ns) + i128::from(realtime_minus_monotonic_ns))
                .clamp(0, i128::from(u64::MAX)) as u64,
        }
    }

    /// The metadata record [`TIME_METADATA`]: the base, what it means, and the offset.
    pub fn metadata(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        let note = match *self {
            TimeBase::Simulation => {
                m.insert("base".to_string(), "simulation".to_string());
                "log and publish times, and the timestamps of the foxglove messages, are \
                 simulation time since the start of the mission (header.sim_time_s), ns; \
                 header.publish_ns stamps wall time (CLOCK_MONOTONIC)"
            }
            TimeBase::Wall {
                realtime_minus_monotonic_ns,
            } => {
                m.insert("base".to_string(), "wall".to_string());
                m.insert(
                    "realtime_minus_monotonic_ns".to_string(),
                    realtime_minus_monotonic_ns.to_string(),
                );
                "log and publish times, and the timestamps of the foxglove messages, are \
                 wall-clock time, ns since the UNIX epoch: each sample's publish stamp \
                 header.publish_ns (CLOCK_MONOTONIC) plus realtime_minus_monotonic_ns, \
                 measured when this file was started; the scene is drawn at the time of its \
                 navigation sample; simulation time is header.sim_time_s"
            }
        };
        m.insert("note".to_string(), note.to_string());
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `base` stamps a sample at `sim_time_s` published at `publish_ns` with `expected`.
    fn check(base: TimeBase, sim_time_s: f64, publish_ns: u64, expected: u64) {
        let mut header = Header::new(7, sim_time_s);
        header.publish_ns = publish_ns;
        assert_eq!(base.log_time_ns(&header), expected, "{base:?} {header:?}");
    }

    #[test]
    fn log_times_follow_the_base() {
        let wall = |offset| TimeBase::Wall {
            realtime_minus_monotonic_ns: offset,
        };
        let cases = [
            (TimeBase::Simulation, 1.5, 99, 1_500_000_000),
            (TimeBase::Simulation, 0.0, 99, 0),
            (TimeBase::Simulation, -2.0, 99, 0),
            (
                wall(1_700_000_000_000_000_000),
                1.5,
                2_000,
                1_700_000_000_000_002_000,
            ),
            (wall(-500), 1.5, 2_000, 1_500),
            // A stamp the offset would move below the epoch or beyond u64 saturates.
            (wall(-5_000), 1.5, 2_000, 0),
            (wall(i64::MAX), 1.5, u64::MAX, u64::MAX),
        ];
        for (base, sim, publish, expected) in cases {
            check(base, sim, publish, expected);
        }
    }

    #[test]
    fn the_metadata_names_the_base_and_its_offset() {
        let sim = TimeBase::Simulation.metadata();
        assert_eq!(sim["base"], "simulation");
        assert!(!sim.contains_key("realtime_minus_monotonic_ns"));
        let wall = TimeBase::Wall {
            realtime_minus_monotonic_ns: -42,
        }
        .metadata();
        assert_eq!(wall["base"], "wall");
        assert_eq!(wall["realtime_minus_monotonic_ns"], "-42");
        assert!(wall["note"].contains("UNIX epoch"));
    }
}
