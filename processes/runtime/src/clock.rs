//! The shared wall clock.

/// Nanoseconds of `CLOCK_MONOTONIC`, the clock every process on the machine shares, so stamps
/// taken in two processes can be subtracted.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    (ts.tv_sec as u64) * 1_000_000_000 + ts.tv_nsec as u64
}

/// CLOCK_REALTIME minus CLOCK_MONOTONIC, ns: what turns a monotonic stamp into wall-clock
/// time since the UNIX epoch. Read between two monotonic readings and taken at their midpoint.
pub fn realtime_minus_monotonic_ns() -> i64 {
    let before = monotonic_ns();
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_REALTIME always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_REALTIME, &mut ts) };
    let after = monotonic_ns();
    let realtime = i128::from(ts.tv_sec) * 1_000_000_000 + i128::from(ts.tv_nsec);
    let monotonic = (i128::from(before) + i128::from(after)) / 2;
    (realtime - monotonic).clamp(i128::from(i64::MIN), i128::from(i64::MAX)) as i64
}

/// Sleeps until `deadline_ns` of CLOCK_MONOTONIC (an absolute time, so a periodic loop does not
/// drift). Returns false when SIGTERM or SIGINT ended the sleep early.
pub fn sleep_until(deadline_ns: u64) -> bool {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; the remainder pointer may be null with TIMER_ABSTIME.
        let r = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                core::ptr::null_mut(),
            )
        };
        match r {
            0 => return true,
            libc::EINTR if crate::signals::stop_requested() => return false,
            libc::EINTR => continue,
            _ => return true,
        }
    }
}
