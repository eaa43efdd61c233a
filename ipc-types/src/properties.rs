//! Random bit patterns of every sample type against `Validate`: a sample is accepted exactly
//! when every number a consumer reads is finite and every count and range check holds.

use crate::*;
use proptest::prelude::*;

/// One 8-byte word of a sample of `n` words: mostly finite numbers in the range of the
/// vehicle's (more often positive, like radii, or within a radian, like angles), often a small integer (a count), and, less than once per sample on average, NaN,
/// an infinity, any float at all (extremes, subnormals) or any bits at all. A sample is then
/// free of every special value about half of the time, whatever its size.
fn word(n: u32) -> impl Strategy<Value = u64> {
    prop_oneof![
        5 * n => (0.0f64..1e3).prop_map(f64::to_bits),
        2 * n => (-1.0f64..1.0).prop_map(f64::to_bits),
        n => (-1e3f64..0.0).prop_map(f64::to_bits),
        2 * n => 0u64..=(MAX_OBSTACLES as u64 + 4),
        1 => any::<f64>().prop_map(f64::to_bits),
        1 => any::<u64>(),
        1 => Just(f64::NAN.to_bits()),
        1 => Just((-f64::NAN).to_bits()),
        1 => Just(f64::INFINITY.to_bits()),
        1 => Just(f64::NEG_INFINITY.to_bits()),
    ]
}

/// The words of one sample of type `T`.
fn words<T: Topic>() -> impl Strategy<Value = Vec<u64>> {
    assert_eq!(core::mem::size_of::<T>() % 8, 0, "{}", T::NAME);
    let n = core::mem::size_of::<T>() / 8;
    prop::collection::vec(word(n as u32), n)
}

/// A sample of type `T` with the bits of `words`.
fn from_words<T: Topic>(words: &[u64]) -> T {
    let mut sample = T::default();
    assert_eq!(words.len() * 8, core::mem::size_of::<T>());
    // SAFETY: every sample type is `repr(C)` of integers, floats and byte arrays (the layouts
    // are pinned above), so every bit pattern is a valid value, and the copy is exactly its size.
    unsafe {
        core::ptr::copy_nonoverlapping(
            words.as_ptr().cast::<u8>(),
            (&mut sample as *mut T).cast::<u8>(),
            core::mem::size_of::<T>(),
        )
    };
    sample
}

fn has_null(value: &serde_json::Value) -> bool {
    match value {
        serde_json::Value::Null => true,
        serde_json::Value::Array(a) => a.iter().any(has_null),
        serde_json::Value::Object(o) => o.values().any(has_null),
        _ => false,
    }
}

/// Runs `cases` random samples of `T`: `Validate` must accept a sample exactly when every float
/// a consumer reads is finite and `in_range` holds. The floats are found independently of
/// `Validate`: the sample's JSON holds every field (of the valid entries only), and JSON writes a
/// non-finite float as null. Then the same for every word of a full, valid sample spoilt in turn
/// with each of [`SPOILERS`]. Both verdicts must occur, or the cases prove nothing.
fn check<T: Topic>(cases: u32, in_range: fn(&T) -> bool) {
    let accepted = std::cell::Cell::new(0u32);
    let refused = std::cell::Cell::new(0u32);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let result = runner.run(&words::<T>(), |w| {
        let sample: T = from_words(&w);
        let json = serde_json::to_value(sample).expect("serialises");
        let expected = !has_null(&json) && in_range(&sample);
        let verdict = sample.validate();
        prop_assert_eq!(
            verdict.is_ok(),
            expected,
            "{}: validate says {:?} of {:?}",
            T::NAME,
            verdict,
            sample
        );
        let count = if expected { &accepted } else { &refused };
        count.set(count.get() + 1);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{}: {e}", T::NAME);
    }
    // Then every word of a full, valid sample spoilt in turn, so that no field escapes.
    let n = core::mem::size_of::<T>() / 8;
    let base = vec![FULL; n];
    assert!(
        from_words::<T>(&base).validate().is_ok(),
        "{}: base",
        T::NAME
    );
    for i in 0..n {
        for spoilt in SPOILERS {
            let mut w = base.clone();
            w[i] = spoilt;
            let sample: T = from_words(&w);
            let json = serde_json::to_value(sample).expect("serialises");
            let expected = !has_null(&json) && in_range(&sample);
            assert_eq!(
                sample.validate().is_ok(),
                expected,
                "{}: word {i} = {spoilt:#x}: validate says {:?}",
                T::NAME,
                sample.validate()
            );
            let count = if expected { &accepted } else { &refused };
            count.set(count.get() + 1);
        }
    }
    println!(
        "{}: {} accepted, {} refused",
        T::NAME,
        accepted.get(),
        refused.get()
    );
    assert!(
        accepted.get() > 0 && refused.get() > 0,
        "{}: {} accepted, {} refused",
        T::NAME,
        accepted.get(),
        refused.get()
    );
}

/// A word that is valid wherever it lands: as a float a tiny positive (subnormal) number, within
/// every range; as two `u32` halves, 16 each, so every count is the full capacity and every
/// entry of an array is read.
const FULL: u64 = (MAX_OBSTACLES as u64) << 32 | MAX_OBSTACLES as u64;
/// What each word of a valid sample is spoilt with in turn: NaN, infinities, a negative and a
/// large number (out of the ranges of radii, angles and fins), numbers beyond the world's
/// extent and speeds (see `check`), and a count beyond capacity.
const SPOILERS: [u64; 8] = [
    0x7ff8_0000_0000_0000,
    0x7ff0_0000_0000_0000,
    0xfff0_0000_0000_0000,
    0xbff0_0000_0000_0000,
    0x4000_0000_0000_0000,
    0x4170_0000_0000_0000,
    0x40a0_0000_0000_0000,
    (MAX_OBSTACLES as u64 + 1) << 32 | (MAX_OBSTACLES as u64 + 1),
];

/// The schedule's seed: the same cases every run.
const SEED: u64 = 0x1ce0_7e25;
/// Cases per sample type; fewer for the two large obstacle arrays (a case is one sample).
const CASES: u32 = 1000;
const ARRAY_CASES: u32 = 200;

fn within(values: &[f64], max: f64) -> bool {
    values.iter().all(|v| v.abs() <= max)
}

/// The valid entries' ranges: centre, velocity, radius.
fn entries_in_range(count: u32, entries: impl Iterator<Item = ([f64; 3], [f64; 3], f64)>) -> bool {
    count as usize <= MAX_OBSTACLES
        && entries.take(count as usize).all(|(p, v, r)| {
            within(&p, MAX_COORDINATE_M)
                && within(&v, MAX_SPEED_MPS)
                && (0.0..=MAX_COORDINATE_M).contains(&r)
        })
}

#[test]
fn validate_refuses_exactly_the_non_finite_and_out_of_range() {
    use core::f64::consts::{FRAC_PI_2, PI};
    check::<NavState>(CASES, |s| {
        let [roll, pitch, yaw] = s.euler_rad;
        within(&s.position_m, MAX_COORDINATE_M)
            && within(&[roll, yaw], PI)
            && within(&[pitch], FRAC_PI_2)
            && within(&s.velocity_body_mps, MAX_SPEED_MPS)
            && within(&s.velocity_ned_mps, MAX_SPEED_MPS)
            && within(&s.rates_body_radps, MAX_RATE_RADPS)
            && within(&[s.rudder_rad, s.stern_rad], FIN_ANGLE_SANITY_LIMIT_RAD)
    });
    check::<ObstacleTruth>(ARRAY_CASES, |s| {
        entries_in_range(
            s.count,
            s.obstacles
                .iter()
                .map(|o| (o.position_m, o.velocity_mps, o.radius_m)),
        )
    });
    check::<ObstacleTracks>(ARRAY_CASES, |s| {
        entries_in_range(
            s.count,
            s.tracks
                .iter()
                .map(|t| (t.position_m, t.velocity_mps, t.radius_m)),
        )
    });
    check::<Guidance>(CASES, |s| {
        s.obstacle_count as usize <= MAX_OBSTACLES
            && within(&[s.heading_cmd_rad], PI)
            && within(&[s.pitch_cmd_rad], FRAC_PI_2)
    });
    check::<FinCommand>(CASES, |s| {
        within(
            &[s.rudder_cmd_rad, s.stern_cmd_rad],
            FIN_ANGLE_SANITY_LIMIT_RAD,
        )
    });
    check::<Actuators>(CASES, |s| {
        within(
            &[
                s.rudder_rad,
                s.stern_rad,
                s.rudder_demand_rad,
                s.stern_demand_rad,
            ],
            FIN_ANGLE_SANITY_LIMIT_RAD,
        ) && within(&[s.speed_reference_mps], MAX_SPEED_MPS)
    });
    check::<StageTiming>(CASES, |_| true);
    check::<SupervisorEvent>(CASES, |_| true);
    check::<RunControl>(CASES, |_| true);
}
