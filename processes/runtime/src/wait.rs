//! Sleeping on several inputs at once: [`wait_any`] and its variants wait in `ppoll(2)` on the
//! inputs' event descriptors and the stop descriptor, so a stop that lands just before the
//! sleep still ends it.

use crate::node::RuntimeError;
use crate::signals::stop_requested;
use std::time::Duration;

/// Something [`wait_any`] can sleep on.
pub trait Wakeable {
    /// The file descriptor that becomes readable when a sample was published (negative: none,
    /// the input never wakes a wait).
    fn wake_fd(&self) -> i32;
    /// Told by [`wait_any`] that its descriptor was readable: a wake-up is pending.
    fn woken(&self) {}
}

/// Why [`wait_any`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitOutcome {
    /// At least one input has a wake-up pending.
    Woken,
    /// The timeout passed.
    Timeout,
    /// SIGTERM or SIGINT arrived.
    Stop,
}

/// Most inputs one wait takes.
const MAX_INPUTS: usize = 16;

/// The poll entries of `inputs` (room for one more after them).
fn input_fds(inputs: &[&dyn Wakeable]) -> Result<[libc::pollfd; MAX_INPUTS + 1], RuntimeError> {
    if inputs.len() > MAX_INPUTS {
        return Err(RuntimeError::Setup(format!(
            "at most {MAX_INPUTS} inputs per wait"
        )));
    }
    let mut fds = [libc::pollfd {
        fd: -1,
        events: 0,
        revents: 0,
    }; MAX_INPUTS + 1];
    for (slot, input) in fds.iter_mut().zip(inputs) {
        slot.fd = input.wake_fd();
        slot.events = libc::POLLIN;
    }
    Ok(fds)
}

/// Sleeps until one of `inputs` is woken, the timeout passes (`None`: no timeout; nanosecond
/// resolution) or a stop is requested. Never spins.
pub fn wait_any(
    inputs: &[&dyn Wakeable],
    timeout: Option<Duration>,
) -> Result<WaitOutcome, RuntimeError> {
    if stop_requested() {
        return Ok(WaitOutcome::Stop);
    }
    // The inputs, then the stop descriptor: a signal that came after the check above still
    // ends the wait.
    let mut fds = input_fds(inputs)?;
    fds[inputs.len()] = libc::pollfd {
        fd: crate::signals::stop_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let timespec = timeout.map(|t| libc::timespec {
        tv_sec: t.as_secs().min(i64::MAX as u64) as libc::time_t,
        tv_nsec: t.subsec_nanos() as libc::c_long,
    });
    let timeout_ptr = timespec
        .as_ref()
        .map_or(core::ptr::null(), |t| t as *const libc::timespec);
    // SAFETY: `fds` holds `inputs.len() + 1` initialised pollfd entries; `timeout_ptr` is null or
    // points to a timespec that outlives the call; a null signal mask keeps the current one.
    let ready = unsafe {
        libc::ppoll(
            fds.as_mut_ptr(),
            (inputs.len() + 1) as libc::nfds_t,
            timeout_ptr,
            core::ptr::null(),
        )
    };
    if ready < 0 {
        let error = std::io::Error::last_os_error();
        if error.kind() == std::io::ErrorKind::Interrupted {
            return Ok(if stop_requested() {
                WaitOutcome::Stop
            } else {
                WaitOutcome::Woken
            });
        }
        return Err(RuntimeError::Wait(error));
    }
    for (slot, input) in fds.iter().zip(inputs) {
        if slot.revents != 0 {
            input.woken();
        }
    }
    if stop_requested() {
        return Ok(WaitOutcome::Stop);
    }
    Ok(if ready == 0 {
        WaitOutcome::Timeout
    } else {
        WaitOutcome::Woken
    })
}

/// Sleeps until one of `inputs` is woken or `timeout` passes, whether or not a stop has been
/// requested: for a supervisor that has been asked to stop and now waits for its children to
/// finish (a child given SIGTERM needs the time to close its files; [`wait_any`] would return
/// at once). Returns [`WaitOutcome::Woken`] or [`WaitOutcome::Timeout`], never `Stop`.
pub fn wait_any_through_stop(
    inputs: &[&dyn Wakeable],
    timeout: Duration,
) -> Result<WaitOutcome, RuntimeError> {
    let mut fds = input_fds(inputs)?;
    let deadline = std::time::Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        let timespec = libc::timespec {
            tv_sec: left.as_secs().min(i64::MAX as u64) as libc::time_t,
            tv_nsec: left.subsec_nanos() as libc::c_long,
        };
        // SAFETY: `fds` holds `inputs.len()` initialised pollfd entries; `timespec` outlives
        // the call; a null signal mask keeps the current one.
        let ready = unsafe {
            libc::ppoll(
                fds.as_mut_ptr(),
                inputs.len() as libc::nfds_t,
                &timespec,
                core::ptr::null(),
            )
        };
        if ready < 0 {
            let error = std::io::Error::last_os_error();
            if error.kind() == std::io::ErrorKind::Interrupted {
                // A signal (another SIGINT, a SIGCHLD): wait on for the time left.
                continue;
            }
            return Err(RuntimeError::Wait(error));
        }
        for (slot, input) in fds.iter().zip(inputs) {
            if slot.revents != 0 {
                input.woken();
            }
        }
        return Ok(if ready == 0 {
            WaitOutcome::Timeout
        } else {
            WaitOutcome::Woken
        });
    }
}

/// [`wait_any`] with an absolute deadline in ns of CLOCK_MONOTONIC.
pub fn wait_any_until(
    inputs: &[&dyn Wakeable],
    deadline_ns: u64,
) -> Result<WaitOutcome, RuntimeError> {
    let now = crate::clock::monotonic_ns();
    if now >= deadline_ns {
        return Ok(if stop_requested() {
            WaitOutcome::Stop
        } else {
            WaitOutcome::Timeout
        });
    }
    wait_any(inputs, Some(Duration::from_nanos(deadline_ns - now)))
}
