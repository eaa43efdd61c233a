//! What the planner stage reads from a sonar track (`auv_planner::obstacle_input`): its
//! centre, velocity and radius as they are, and the standard deviation of its velocity along
//! the least certain direction, from the covariance.

use auv_planner::obstacle_input;
use ipc_types::Track;

/// A covariance with `velocity` as its 3x3 velocity block, 4 m^2 on the position diagonal and
/// no cross terms.
fn covariance(velocity: [[f64; 3]; 3]) -> [[f64; 6]; 6] {
    let mut c = [[0.0; 6]; 6];
    for i in 0..3 {
        c[i][i] = 4.0;
        for j in 0..3 {
            c[i + 3][j + 3] = velocity[i][j];
        }
    }
    c
}

fn diagonal(d: [f64; 3]) -> [[f64; 3]; 3] {
    [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
}

/// `covariance` gives the velocity deviation `want` (m/s), and the input is valid as long as
/// it is finite.
fn check(name: &str, covariance: [[f64; 6]; 6], want: f64) {
    let track = Track {
        id: 7,
        position_m: [1.0, 2.0, 3.0],
        velocity_mps: [0.5, -0.5, 0.25],
        radius_m: 60.0,
        covariance,
        ..Track::default()
    };
    let o = obstacle_input(&track);
    assert_eq!(o.id, 7, "{name}");
    assert_eq!(o.position_m.as_slice(), &track.position_m, "{name}");
    assert_eq!(o.velocity_mps.as_slice(), &track.velocity_mps, "{name}");
    assert_eq!(o.radius_m, 60.0, "{name}");
    let got = o.velocity_std_mps;
    if want.is_nan() {
        assert!(got.is_nan(), "{name}: {got}");
    } else {
        assert!((got - want).abs() < 1e-12, "{name}: {got}, want {want}");
    }
    assert_eq!(o.is_valid(), want.is_finite(), "{name}: validity");
}

#[test]
fn a_track_s_velocity_deviation_is_that_of_its_least_certain_direction() {
    // [[2, 1, 0], [1, 2, 0], [0, 0, 1]] has the eigenvalues 3, 1 and 1.
    let coupled = [[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 1.0]];
    let mut with_cross_terms = covariance(diagonal([0.25; 3]));
    // Position-velocity cross terms and the position block do not enter it.
    with_cross_terms[0][3] = 1.5;
    with_cross_terms[3][0] = 1.5;
    with_cross_terms[1][1] = 100.0;
    let mut lopsided = covariance(coupled);
    // Only the mean of the two off-diagonal halves counts: this is `coupled` again.
    lopsided[3][4] = 0.0;
    lopsided[4][3] = 2.0;
    let mut not_finite = covariance(diagonal([1.0; 3]));
    not_finite[4][4] = f64::INFINITY;
    for (name, c, want) in [
        (
            "exact (the ideal sensor)",
            covariance(diagonal([0.0; 3])),
            0.0,
        ),
        (
            "diagonal: the largest",
            covariance(diagonal([0.04, 0.01, 2.25])),
            1.5,
        ),
        (
            "coupled: the largest eigenvalue",
            covariance(coupled),
            3f64.sqrt(),
        ),
        ("cross terms left out", with_cross_terms, 0.5),
        ("not symmetric: its symmetric part", lopsided, 3f64.sqrt()),
        (
            "a negative variance counts as none",
            covariance(diagonal([-4.0; 3])),
            0.0,
        ),
        ("not finite: ignored", not_finite, f64::NAN),
    ] {
        check(name, c, want);
    }
}
