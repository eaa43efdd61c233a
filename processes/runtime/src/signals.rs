//! SIGTERM and SIGINT end a process cleanly: the handler raises a flag and makes the stop
//! descriptor (an eventfd) readable. Every blocking wait of the runtime polls that descriptor
//! beside its inputs, so a signal that arrives between a wait's check of the flag and its
//! sleep still ends the wait: the descriptor stays readable from the first stop on.

use std::os::fd::{AsRawFd, BorrowedFd, IntoRawFd};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
/// The first stop signal that arrived, or 0 (none, or a [`request_stop`]).
static SIGNAL: AtomicI32 = AtomicI32::new(0);
/// The stop eventfd, or -1 before [`install_stop_handlers`]. Once published it is never
/// closed.
static STOP_FD: AtomicI32 = AtomicI32::new(-1);

/// Raises the flag and makes the stop descriptor readable. Async-signal-safe: an atomic store,
/// an atomic load and one `write(2)` (rustix's system call: no allocation, no lock, no errno).
fn raise() {
    STOP.store(true, Ordering::SeqCst);
    if let Some(fd) = stop_fd() {
        // A failure (the counter full) leaves the descriptor readable, which is all that counts.
        let _ = rustix::io::write(fd, &1u64.to_ne_bytes());
    }
}

extern "C" fn on_signal(signal: libc::c_int) {
    // Only the first counts; a compare-exchange on an atomic is async-signal-safe.
    let _ = SIGNAL.compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst);
    raise();
}

/// Creates the stop descriptor and installs the handlers for SIGTERM and SIGINT (without
/// `SA_RESTART`, so a blocked `poll` also returns).
pub fn install_stop_handlers() -> std::io::Result<()> {
    if STOP_FD.load(Ordering::SeqCst) < 0 {
        use rustix::event::{eventfd, EventfdFlags};
        let fd = eventfd(0, EventfdFlags::CLOEXEC | EventfdFlags::NONBLOCK)?;
        if STOP_FD
            .compare_exchange(-1, fd.as_raw_fd(), Ordering::SeqCst, Ordering::SeqCst)
            .is_ok()
        {
            // Published: open for the rest of the process.
            let _ = fd.into_raw_fd();
        }
        // Otherwise another thread published its own first, and this one closes when dropped.
    }
    if stop_requested() {
        raise();
    }
    for signal in [libc::SIGTERM, libc::SIGINT] {
        // SAFETY: a zeroed sigaction is valid; the handler only touches atomics and calls
        // write, which are async-signal-safe.
        let result = unsafe {
            let mut action: libc::sigaction = core::mem::zeroed();
            action.sa_sigaction = on_signal as *const () as usize;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, core::ptr::null_mut())
        };
        if result != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// Whether SIGTERM or SIGINT has arrived (or [`request_stop`] was called).
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// The signal that stopped the process, when one did (`libc::SIGTERM` or `libc::SIGINT`):
/// `None` before a stop and after a [`request_stop`] without one.
pub fn stop_signal() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        signal => Some(signal),
    }
}

/// Asks the process's loops to end, as a signal would.
pub fn request_stop() {
    raise();
}

/// The descriptor that becomes readable at the first stop and stays so, or `None` when the stop
/// handlers are not installed.
pub(crate) fn stop_fd() -> Option<BorrowedFd<'static>> {
    let fd = STOP_FD.load(Ordering::SeqCst);
    // SAFETY: a published stop descriptor is open and is never closed.
    (fd >= 0).then(|| unsafe { BorrowedFd::borrow_raw(fd) })
}
