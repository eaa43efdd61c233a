//! The shared wall clock.

use rustix::time::{clock_gettime, ClockId};

/// Nanoseconds of `CLOCK_MONOTONIC`, the clock every process on the machine shares, so stamps
/// taken in two processes can be subtracted.
pub fn monotonic_ns() -> u64 {
    let ts = clock_gettime(ClockId::Monotonic);
    (ts.tv_sec as u64) * 1_000_000_000 + ts.tv_nsec as u64
}

/// CLOCK_REALTIME minus CLOCK_MONOTONIC, ns: what turns a monotonic stamp into wall-clock
/// time since the UNIX epoch. Read between two monotonic readings and taken at their midpoint.
pub fn realtime_minus_monotonic_ns() -> i64 {
    let before = monotonic_ns();
    let ts = clock_gettime(ClockId::Realtime);
    let after = monotonic_ns();
    let realtime = i128::from(ts.tv_sec) * 1_000_000_000 + i128::from(ts.tv_nsec);
    let monotonic = (i128::from(before) + i128::from(after)) / 2;
    (realtime - monotonic).clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64
}
