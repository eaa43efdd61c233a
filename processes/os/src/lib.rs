//! A process of the stack and its operating system, without the transport (iceoryx2 is the
//! runtime's): the [`ProcessSettings`] of a child's `[process]` table (its [`OsOptions`]: CPU
//! affinity, SCHED_FIFO or SCHED_BATCH, niceness, locked memory; its input timeout, its
//! [`Delivery`] policy and the [`InjectedFault`]s it plays), what the machine allows a run
//! ([`allowed_cpus`], [`fifo_permitted`]) and the machine-wide bound on how long an idle CPU may
//! take to wake ([`WakeLatencyBound`]), and [`pidfd_open`], the wait for another process's end. The launch file's model builds these settings and the
//! runtime applies them; neither needs the other for it.

mod os;
mod settings;

use std::os::fd::OwnedFd;

pub use os::{
    allowed_cpus, available_cpus, cpu_wake_latency_us, fifo_permitted, OsOptions, WakeLatencyBound,
    CPU_WAKE_LATENCY_DEVICE, MAX_FIFO_PRIORITY,
};
pub use settings::{Delivery, FaultEffect, InjectedFault, ProcessSettings, PROCESS_TABLE};

/// A descriptor that becomes readable when process `pid` ends (`pidfd_open(2)`): a wait for any
/// process the caller can see, its own child or not, without polling and without the race of a
/// reused pid.
pub fn pidfd_open(pid: u32) -> std::io::Result<OwnedFd> {
    let pid = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
        .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::InvalidInput))?;
    Ok(rustix::process::pidfd_open(
        pid,
        rustix::process::PidfdFlags::empty(),
    )?)
}
