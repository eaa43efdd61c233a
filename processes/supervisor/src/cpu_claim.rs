//! [`CpuClaim`]: a CPU that one lockstep run's control loop has to itself among the runs of
//! this user on this machine.
//!
//! A lockstep cycle is a chain of hand-overs (plant, sonar, planner, autopilot, plant), each a
//! wake-up; on one CPU a wake-up costs a few microseconds, across the CPUs of a virtual machine
//! ten times that. So a lockstep run pins its four stages to one CPU and its observers to the
//! others. Several runs at once must not pile their loops onto the same CPU: each run claims
//! its loop's CPU by binding an abstract Unix socket named after the CPU and the user. The
//! kernel frees the name when the process ends however it ends, so a killed run leaves no
//! claim and no file behind. When every CPU is claimed, a run goes unpinned.

use std::os::fd::OwnedFd;
use std::os::linux::net::SocketAddrExt;
use std::os::unix::net::{SocketAddr, UnixDatagram};

/// A claimed CPU, held as long as this value lives.
#[derive(Debug)]
pub struct CpuClaim {
    cpu: usize,
    _name: OwnedFd,
}

impl CpuClaim {
    /// Claims the first of `cpus` that no other run of this user has claimed.
    pub fn first_free_among(mut cpus: impl Iterator<Item = usize>) -> Option<CpuClaim> {
        cpus.find_map(CpuClaim::try_claim)
    }

    /// Claims `cpu`, or `None` when another run holds it (or the socket cannot be made).
    pub fn try_claim(cpu: usize) -> Option<CpuClaim> {
        let name = claim_name(cpu);
        let address = SocketAddr::from_abstract_name(name.as_bytes()).ok()?;
        let socket = UnixDatagram::bind_addr(&address).ok()?;
        Some(CpuClaim {
            cpu,
            _name: socket.into(),
        })
    }

    pub fn cpu(&self) -> usize {
        self.cpu
    }
}

/// The abstract socket name of `cpu`'s claim: per user, so runs of two users do not meet.
fn claim_name(cpu: usize) -> String {
    let uid = rustix::process::geteuid().as_raw();
    format!("auv-{uid}-lockstep-loop-cpu-{cpu}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Claims well above any real CPU number, so the test never meets a run's claim.
    const BASE: usize = 100_000;

    #[test]
    fn a_claimed_cpu_is_refused_until_its_claim_ends() {
        let first = CpuClaim::try_claim(BASE).expect("a free CPU can be claimed");
        assert_eq!(first.cpu(), BASE);
        assert!(CpuClaim::try_claim(BASE).is_none(), "claimed twice");
        let second = CpuClaim::try_claim(BASE + 1).expect("another CPU is free");
        drop(first);
        let again = CpuClaim::try_claim(BASE).expect("free again once dropped");
        let third = CpuClaim::first_free_among(BASE..BASE + 3).expect("one is left");
        assert_eq!(third.cpu(), BASE + 2, "the first free one");
        assert!(
            CpuClaim::first_free_among(BASE..BASE + 3).is_none(),
            "all taken"
        );
        drop((second, again, third));
    }
}
