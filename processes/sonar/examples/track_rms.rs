//! Track accuracy of a run, from its MCAP log: each published track is compared with the
//! nearest true obstacle of the same cycle (`auv/obstacle_tracks` against `auv/obstacle_truth`),
//! and the vehicle (`auv/nav_state`) with every obstacle for the clearance.
//!
//! ```sh
//! cargo run --release -p auv-sonar --example track_rms -- logs/fig17_sonar-....mcap
//! ```
//!
//! Prints, for confirmed tracks and for confirmed plus coasting ones (what the planner uses):
//! the number of track-cycles, the position and velocity RMS and maximum error; then per
//! obstacle the minimum clearance (centre distance minus radius), the first cycle with a
//! non-tentative track within 10 m, and the share of cycles with the obstacle's surface within
//! the 150 m avoidance radius that had such a track.

use ipc_types::{NavState, ObstacleTracks, ObstacleTruth, Topic};
use serde_json::Value;
use std::collections::BTreeMap;
use std::process::ExitCode;

type V3 = [f64; 3];

fn v3(v: &Value) -> Option<V3> {
    let a = v.as_array()?;
    Some([
        a.first()?.as_f64()?,
        a.get(1)?.as_f64()?,
        a.get(2)?.as_f64()?,
    ])
}

fn dist(a: &V3, b: &V3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[derive(Default)]
struct Errors {
    count: usize,
    position2: f64,
    velocity2: f64,
    position_max: f64,
    velocity_max: f64,
}

impl Errors {
    fn add(&mut self, position_m: f64, velocity_mps: f64) {
        self.count += 1;
        self.position2 += position_m * position_m;
        self.velocity2 += velocity_mps * velocity_mps;
        self.position_max = self.position_max.max(position_m);
        self.velocity_max = self.velocity_max.max(velocity_mps);
    }

    fn print(&self, what: &str) {
        let n = self.count.max(1) as f64;
        println!(
            "{what:<22} {:>7} track-cycles  position RMS {:6.3} m (max {:7.3})  \
             velocity RMS {:6.3} m/s (max {:6.3})",
            self.count,
            (self.position2 / n).sqrt(),
            self.position_max,
            (self.velocity2 / n).sqrt(),
            self.velocity_max
        );
    }
}

struct Obstacle {
    id: u64,
    position_m: V3,
    velocity_mps: V3,
    radius_m: f64,
}

struct TrackSample {
    status: u64,
    position_m: V3,
    velocity_mps: V3,
}

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: track_rms LOG.mcap");
        return ExitCode::from(2);
    };
    let messages = match auv_logger::read_messages(&path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("track_rms: {path}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut truth: BTreeMap<u64, Vec<Obstacle>> = BTreeMap::new();
    let mut tracks: BTreeMap<u64, Vec<TrackSample>> = BTreeMap::new();
    let mut vehicle: BTreeMap<u64, V3> = BTreeMap::new();
    for m in &messages {
        let Some(cycle) = m.json["header"]["cycle"].as_u64() else {
            continue;
        };
        match m.topic.as_str() {
            ObstacleTruth::NAME => {
                let list = m.json["obstacles"].as_array().cloned().unwrap_or_default();
                let count = m.json["count"].as_u64().unwrap_or(0) as usize;
                truth.insert(
                    cycle,
                    list.iter()
                        .take(count)
                        .filter_map(|o| {
                            Some(Obstacle {
                                id: o["id"].as_u64()?,
                                position_m: v3(&o["position_m"])?,
                                velocity_mps: v3(&o["velocity_mps"])?,
                                radius_m: o["radius_m"].as_f64()?,
                            })
                        })
                        .collect(),
                );
            }
            ObstacleTracks::NAME => {
                let list = m.json["tracks"].as_array().cloned().unwrap_or_default();
                let count = m.json["count"].as_u64().unwrap_or(0) as usize;
                tracks.insert(
                    cycle,
                    list.iter()
                        .take(count)
                        .filter_map(|t| {
                            Some(TrackSample {
                                status: t["status"].as_u64()?,
                                position_m: v3(&t["position_m"])?,
                                velocity_mps: v3(&t["velocity_mps"])?,
                            })
                        })
                        .collect(),
                );
            }
            NavState::NAME => {
                if let Some(p) = v3(&m.json["position_m"]) {
                    vehicle.insert(cycle, p);
                }
            }
            _ => {}
        }
    }
    const CONFIRMED: u64 = 1;
    const COASTING: u64 = 2;
    const AVOIDANCE_RADIUS_M: f64 = 150.0;
    const MATCH_M: f64 = 10.0;
    let mut confirmed = Errors::default();
    let mut used = Errors::default();
    let mut coasting = Errors::default();
    let mut clearance: BTreeMap<u64, (f64, u64)> = BTreeMap::new();
    let mut first_track: BTreeMap<u64, u64> = BTreeMap::new();
    let mut near: BTreeMap<u64, (usize, usize)> = BTreeMap::new();
    let mut false_tracks = 0usize;
    for (cycle, world) in &truth {
        let published = tracks.get(cycle).map(Vec::as_slice).unwrap_or_default();
        for t in published.iter().filter(|t| t.status != 0) {
            let Some(o) = world.iter().min_by(|a, b| {
                dist(&a.position_m, &t.position_m).total_cmp(&dist(&b.position_m, &t.position_m))
            }) else {
                false_tracks += 1;
                continue;
            };
            let ep = dist(&o.position_m, &t.position_m);
            let ev = dist(&o.velocity_mps, &t.velocity_mps);
            if ep > MATCH_M {
                false_tracks += 1;
            }
            used.add(ep, ev);
            match t.status {
                CONFIRMED => confirmed.add(ep, ev),
                COASTING => coasting.add(ep, ev),
                _ => {}
            }
        }
        for o in world {
            let tracked = published
                .iter()
                .any(|t| t.status != 0 && dist(&t.position_m, &o.position_m) <= MATCH_M);
            if tracked {
                first_track.entry(o.id).or_insert(*cycle);
            }
            if let Some(v) = vehicle.get(cycle) {
                let c = dist(v, &o.position_m) - o.radius_m;
                let e = clearance.entry(o.id).or_insert((f64::INFINITY, 0));
                if c < e.0 {
                    *e = (c, *cycle);
                }
                if c <= AVOIDANCE_RADIUS_M {
                    let n = near.entry(o.id).or_insert((0, 0));
                    n.0 += 1;
                    n.1 += usize::from(tracked);
                }
            }
        }
    }
    println!("{path}: {} cycles", truth.len());
    confirmed.print("confirmed");
    coasting.print("coasting");
    used.print("confirmed + coasting");
    println!(
        "non-tentative track-cycles farther than {MATCH_M} m from every obstacle: {false_tracks}"
    );
    for (id, (c, cycle)) in &clearance {
        let (n, tracked) = near.get(id).copied().unwrap_or((0, 0));
        println!(
            "obstacle {id}: min clearance {c:7.2} m at cycle {cycle}; first tracked at cycle {}; \
             tracked in {tracked} of {n} cycles within the avoidance radius",
            first_track
                .get(id)
                .map_or("never".to_string(), |c| c.to_string())
        );
    }
    ExitCode::SUCCESS
}
