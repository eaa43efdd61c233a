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
