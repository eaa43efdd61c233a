//! Sleeping on several inputs at once: [`wait_any`] and its variants wait in `ppoll(2)` on the
//! inputs' event descriptors and the stop descriptor, so a stop that lands just before the
//! sleep still ends it.

use crate::error::RuntimeError;
use crate::signals::stop_requested;
use rustix::event::{PollFd, PollFlags, Timespec};
use std::os::fd::BorrowedFd;
use std::time::Duration;

/// Something [`wait_any`] can sleep on.
pub trait Wakeable {
    /// The file descriptor that becomes readable when a sample was published (`None`: none, the
    /// input never wakes a wait).
    fn wake_fd(&self) -> Option<BorrowedFd<'_>>;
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

/// The descriptors one wait sleeps on: those of its inputs that have one, in the inputs' order,
/// then the stop descriptor when it is watched, each with the index of its input (`None`: the
/// stop descriptor). A fixed array, so a wait allocates nothing.
struct PollSet<'a> {
    /// `None` when there is no descriptor to watch: a wait then sleeps out its timeout.
    fds: Option<[PollFd<'a>; MAX_INPUTS + 1]>,
    owners: [Option<usize>; MAX_INPUTS + 1],
    len: usize,
}

impl<'a> PollSet<'a> {
    /// The set of `inputs` and, when given, `stop`.
    fn new(
        inputs: &[&'a dyn Wakeable],
        stop: Option<BorrowedFd<'a>>,
    ) -> Result<PollSet<'a>, RuntimeError> {
        if inputs.len() > MAX_INPUTS {
            return Err(RuntimeError::Setup(format!(
                "at most {MAX_INPUTS} inputs per wait"
            )));
        }
        let mut entries = inputs
            .iter()
            .enumerate()
            .filter_map(|(i, input)| Some((Some(i), input.wake_fd()?)))
            .chain(stop.map(|fd| (None, fd)));
        let mut set = PollSet {
            fds: None,
            owners: [None; MAX_INPUTS + 1],
            len: 0,
        };
        let Some((owner, fd)) = entries.next() else {
            return Ok(set);
        };
        // Every slot holds a descriptor: the first entry's until it is filled. Only the first
        // `len` reach poll(2).
        let fds = set.fds.insert(core::array::from_fn(|_| {
            PollFd::from_borrowed_fd(fd, PollFlags::IN)
        }));
        set.owners[0] = owner;
        set.len = 1;
        for (owner, fd) in entries {
            fds[set.len] = PollFd::from_borrowed_fd(fd, PollFlags::IN);
            set.owners[set.len] = owner;
            set.len += 1;
        }
        Ok(set)
    }

    /// The entries in use.
    fn entries(&mut self) -> &mut [PollFd<'a>] {
        match &mut self.fds {
            Some(fds) => &mut fds[..self.len],
            None => &mut [],
        }
    }

    /// `ppoll(2)` on the set (a null signal mask keeps the current one): how many descriptors
    /// are readable, 0 when `timeout` (`None`: none) passed first.
    fn poll(&mut self, timeout: Option<&Timespec>) -> std::io::Result<usize> {
        Ok(rustix::event::poll(self.entries(), timeout)?)
    }

    /// Tells every input whose descriptor the last [`PollSet::poll`] found ready that it was
    /// woken.
    fn tell_woken(&mut self, inputs: &[&dyn Wakeable]) {
        let owners = self.owners;
        for (fd, owner) in self.entries().iter().zip(owners) {
            if let Some(input) = owner.and_then(|i| inputs.get(i)) {
                if !fd.revents().is_empty() {
                    input.woken();
                }
            }
        }
    }
}

/// `t` as a timespec, its seconds clamped to `i64::MAX`.
fn timespec(t: Duration) -> Timespec {
    Timespec {
        tv_sec: t.as_secs().min(i64::MAX as u64) as i64,
        tv_nsec: t.subsec_nanos().into(),
    }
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
    let mut set = PollSet::new(inputs, crate::signals::stop_fd())?;
    let timespec = timeout.map(timespec);
    let ready = match set.poll(timespec.as_ref()) {
        Ok(ready) => ready,
        Err(error) if error.kind() == std::io::ErrorKind::Interrupted => {
            return Ok(if stop_requested() {
                WaitOutcome::Stop
            } else {
                WaitOutcome::Woken
            });
        }
        Err(error) => return Err(RuntimeError::Wait(error)),
    };
    set.tell_woken(inputs);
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
    let mut set = PollSet::new(inputs, None)?;
    let deadline = std::time::Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        let ready = match set.poll(Some(&timespec(left))) {
            Ok(ready) => ready,
            // A signal (another SIGINT, a SIGCHLD): wait on for the time left.
            Err(error) if error.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(error) => return Err(RuntimeError::Wait(error)),
        };
        set.tell_woken(inputs);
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

/// Sleeps until `deadline_ns` of CLOCK_MONOTONIC (an absolute time, so a periodic loop does not
/// drift). Returns false when a stop (SIGTERM, SIGINT, [`crate::request_stop`]) ended the sleep
/// early. It is a [`crate::wait_any_until`] on no inputs, so it polls the stop descriptor like
/// every wait: a stop that lands just before the sleep still ends it at once.
pub fn sleep_until(deadline_ns: u64) -> bool {
    loop {
        match wait_any_until(&[], deadline_ns) {
            Ok(WaitOutcome::Stop) => return false,
            Ok(WaitOutcome::Timeout) if crate::clock::monotonic_ns() >= deadline_ns => return true,
            // Woken by nothing (a signal), a timeout a little early, or a failed poll: look at
            // the flag and the clock again; the loop returns by the deadline.
            _ => {}
        }
    }
}
