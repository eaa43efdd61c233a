//! One planner step (geometry, the algorithm's magnitudes, force assembly, commands) with 1, 4
//! and 16 tracked obstacles inside the avoidance sphere, for the default planner (the fuzzy
//! MVFF, 140 gamma rules in two planes per obstacle, with the extension layers: the guard's
//! velocity-obstacle search is most of its cost), the paper's MVFF alone and, for comparison,
//! the paper's constant-magnitude VFF.
//!
//! `cargo bench -p auv-planner --bench step -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use auv_planner::{
    Algorithm, ExtensionsConfig, ObstacleInput, Planner, PlannerConfig, VehicleInput, MAX_OBSTACLES,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector3;

/// Obstacle counts to measure.
const COUNTS: [usize; 3] = [1, 4, 16];
/// The paper's obstacle radius, m.
const OBSTACLE_RADIUS_M: f64 = 60.0;
/// The paper's speed, m/s.
const SPEED_MPS: f64 = 3.0;

/// The vehicle on the paper's track (NED), 150 m along it, flying along it.
fn vehicle() -> VehicleInput {
    let t = Vector3::new(1.0, -1.0, 1.0).normalize();
    VehicleInput {
        position_m: Vector3::new(100.0, -100.0, 100.0) + t * 150.0,
        velocity_mps: t * SPEED_MPS,
        yaw_rad: (-1.0f64).atan2(1.0),
        pitch_rad: -(1.0 / 2.0f64.sqrt()).atan(),
    }
}

/// `n` obstacles around the vehicle, 85 to 140 m away (inside the 150 m onset), in every
/// direction, static and moving, so that different rules fire for each.
fn obstacles(vehicle: &VehicleInput, n: usize) -> Vec<ObstacleInput> {
    (0..n)
        .map(|i| {
            let k = i as f64;
            let azimuth = k * 2.4;
            let elevation = (k * 0.7).sin() * 0.8;
            let range = 85.0 + 55.0 * ((k * 0.37).sin() * 0.5 + 0.5);
            let direction = Vector3::new(
                elevation.cos() * azimuth.cos(),
                elevation.cos() * azimuth.sin(),
                -elevation.sin(),
            );
            let velocity = Vector3::new((k * 1.3).cos(), (k * 0.9).sin(), (k * 0.5).cos() * 0.5)
                * (2.0 * (i % 3) as f64 / 2.0);
            ObstacleInput {
                id: i as u32 + 1,
                position_m: vehicle.position_m + direction * range,
                velocity_mps: velocity,
                radius_m: OBSTACLE_RADIUS_M,
                velocity_std_mps: 0.0,
            }
        })
        .collect()
}

fn planner(algorithm: Algorithm, extensions: &ExtensionsConfig) -> Planner {
    Planner::new(PlannerConfig {
        algorithm,
        extensions: extensions.clone(),
        ..PlannerConfig::default()
    })
    .unwrap_or_else(|e| panic!("configuration refused: {e}"))
}

fn bench_algorithm(
    c: &mut Criterion,
    name: &str,
    algorithm: Algorithm,
    extensions: &ExtensionsConfig,
) {
    let mut group = c.benchmark_group(name);
    let v = vehicle();
    for n in COUNTS {
        let obs = obstacles(&v, n.min(MAX_OBSTACLES));
        let mut p = planner(algorithm.clone(), extensions);
        let g = p.step(&v, &obs);
        assert_eq!(g.obstacle_count, n, "every obstacle inside the sphere");
        group.bench_with_input(BenchmarkId::from_parameter(n), &obs, |b, obs| {
            b.iter(|| black_box(p.step(black_box(&v), black_box(obs))))
        });
    }
    group.finish();
}

fn step(c: &mut Criterion) {
    // The default planner (the paper's MVFF with every extension layer), the paper's MVFF
    // alone, and the paper's VFF alone.
    let default = ExtensionsConfig::default();
    let paper = ExtensionsConfig::paper();
    bench_algorithm(c, "mvff_step", Algorithm::Mvff(Box::default()), &default);
    bench_algorithm(
        c,
        "mvff_paper_step",
        Algorithm::Mvff(Box::default()),
        &paper,
    );
    bench_algorithm(
        c,
        "vff_paper_step",
        PlannerConfig::default().algorithm,
        &paper,
    );
}

criterion_group!(benches, step);
criterion_main!(benches);
