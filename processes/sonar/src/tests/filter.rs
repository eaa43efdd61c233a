//! The constant-velocity filter on synthetic targets with known truth: the error shrinks, and
//! the covariance is consistent (Monte Carlo NEES within its chi-square bounds).

use super::realistic;
use crate::stats::chi_square_quantile;
use crate::{process_noise, transition, CvFilter, FieldOfView, SensorModel, VehiclePose};
use nalgebra::{Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// One Monte Carlo experiment: a target starting `range_m` ahead of a sonar at the origin,
/// truth driven by the filter's own white-acceleration model, measured every `dt_s` with the
/// sensor's polar noise.
#[derive(Clone, Copy)]
struct Case {
    range_m: f64,
    q: f64,
    range_std_m: f64,
    bearing_std_deg: f64,
    dt_s: f64,
    /// The prior velocity standard deviation of the filter, and of the truth's initial
    /// velocity.
    velocity_std_mps: f64,
    steps: usize,
    runs: usize,
    seed: u64,
    /// Bound on the ratio of the position error RMS of the last step to that of the first
    /// (`None` where the process noise keeps the error from shrinking).
    shrink: Option<f64>,
}

/// Runs `case` and checks: the Monte Carlo mean NEES of each step lies in the two-sided 95%
/// interval of chi-square(6 runs) / runs on at least 80% of the steps (5% are expected outside,
/// but the means of neighbouring steps are correlated, so misses come in runs); the mean over all
/// steps lies within 5% of 6; the position error RMS of the last step is
/// within 20% of the filter's own standard deviation and, when `shrink` says so, well below that
/// of the first step.
fn check(case: Case) {
    let config = realistic(|c| {
        c.range_std_m = case.range_std_m;
        c.azimuth_std_deg = case.bearing_std_deg;
        c.elevation_std_deg = case.bearing_std_deg;
        c.seed = case.seed;
        c.initial_velocity_std_mps = case.velocity_std_mps;
    });
    let velocity_std = config.initial_velocity_std_mps;
    let mut sensor = SensorModel::new(&config).expect("valid");
    let mut rng = ChaCha8Rng::seed_from_u64(case.seed ^ 0x5eed);
    let pose = VehiclePose::at(Vector3::zeros());
    let f = transition(case.dt_s);
    let q_chol = process_noise(case.dt_s, case.q)
        .cholesky()
        .expect("Q positive definite")
        .l();
    let mut nees_sum = vec![0.0; case.steps];
    let mut error2_sum = vec![0.0; case.steps];
    let mut trace_sum = vec![0.0; case.steps];
    for _ in 0..case.runs {
        let v0 = Vector3::from_fn(|_, _| velocity_std * rng.sample::<f64, _>(StandardNormal));
        let mut truth = Vector6::new(case.range_m, 10.0, -5.0, v0.x, v0.y, v0.z);
        let measure = |sensor: &mut SensorModel, truth: &Vector6<f64>| {
            let p = truth.fixed_rows::<3>(0).into_owned();
            let polar = FieldOfView::to_polar(&pose, &p);
            sensor.measure(&pose, &polar, 1.0).expect("positive range")
        };
        let first = measure(&mut sensor, &truth);
        let mut filter =
            CvFilter::from_measurement(&first.position_m, &first.covariance_m2, velocity_std);
        for k in 0..case.steps {
            if k > 0 {
                let w = q_chol * Vector6::from_fn(|_, _| rng.sample::<f64, _>(StandardNormal));
                truth = f * truth + w;
                filter = filter.predicted(case.dt_s, case.q);
                let d = measure(&mut sensor, &truth);
                filter
                    .update(&d.position_m, &d.covariance_m2)
                    .expect("update");
            }
            nees_sum[k] += filter.nees(&truth).expect("positive definite");
            error2_sum[k] += (filter.position_m() - truth.fixed_rows::<3>(0)).norm_squared();
            trace_sum[k] += filter.covariance.fixed_view::<3, 3>(0, 0).trace();
        }
    }
    let n = case.runs as f64;
    let low = chi_square_quantile(6.0 * n, 0.025) / n;
    let high = chi_square_quantile(6.0 * n, 0.975) / n;
    let means: Vec<f64> = nees_sum.iter().map(|s| s / n).collect();
    let inside = means.iter().filter(|m| (low..=high).contains(*m)).count();
    let overall = means.iter().sum::<f64>() / means.len() as f64;
    assert!(
        inside as f64 >= 0.8 * case.steps as f64,
        "range {} q {}: {inside} of {} steps in [{low:.2}, {high:.2}]; means {means:.2?}",
        case.range_m,
        case.q,
        case.steps
    );
    assert!(
        (overall - 6.0).abs() < 0.3,
        "range {} q {}: mean NEES {overall:.3}",
        case.range_m,
        case.q
    );
    let rms = |k: usize| (error2_sum[k] / n).sqrt();
    let (first, last) = (rms(0), rms(case.steps - 1));
    let std_last = (trace_sum[case.steps - 1] / n).sqrt();
    assert!(
        (last / std_last - 1.0).abs() < 0.2,
        "range {} q {}: position RMS {last:.3} m, filter's standard deviation {std_last:.3} m",
        case.range_m,
        case.q
    );
    if let Some(ratio) = case.shrink {
        assert!(
            last < ratio * first,
            "range {} q {}: position RMS {first:.3} m first, {last:.3} m last",
            case.range_m,
            case.q
        );
    }
}

#[test]
fn filter_is_consistent_and_converges() {
    let base = Case {
        range_m: 200.0,
        q: 0.01,
        range_std_m: 0.5,
        bearing_std_deg: 0.5,
        dt_s: 0.5,
        velocity_std_mps: 1.0,
        steps: 80,
        runs: 100,
        seed: 11,
        shrink: Some(0.6),
    };
    check(Case { ..base });
    check(Case {
        range_m: 60.0,
        q: 0.5,
        seed: 12,
        shrink: None,
        ..base
    });
    check(Case {
        range_m: 280.0,
        q: 0.001,
        dt_s: 0.25,
        seed: 13,
        ..base
    });
}
