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
/// drift). Returns false when a stop (SIGTERM, SIGINT, [`crate::request_stop`]) ended the sleep
/// early. The sleep polls the stop descriptor with the time left as its timeout, so a stop that
/// lands just before it still ends it at once, as in every wait of the runtime.
pub fn sleep_until(deadline_ns: u64) -> bool {
    loop {
        if crate::signals::stop_requested() {
            return false;
        }
        let now = monotonic_ns();
        if now >= deadline_ns {
            return true;
        }
        let left = deadline_ns - now;
        let timeout = libc::timespec {
            tv_sec: (left / 1_000_000_000) as libc::time_t,
            tv_nsec: (left % 1_000_000_000) as libc::c_long,
        };
        // Negative (no stop handlers installed): poll(2) leaves it out and only the timeout
        // ends the sleep.
        let mut stop = libc::pollfd {
            fd: crate::signals::stop_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd and a timespec that outlive the call; a null signal mask
        // keeps the current one. Whatever ends the call (the timeout, the stop, a signal, an
        // error), the loop looks at the flag and the clock again, and returns by the deadline.
        unsafe { libc::ppoll(&mut stop, 1, &timeout, core::ptr::null()) };
    }
}
