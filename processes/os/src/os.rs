//! Operating-system settings of a process for onboard deployment: CPU affinity, real-time
//! scheduling and locked memory ([`OsOptions`]), and the machine-wide bound on how long an idle
//! CPU may take to wake ([`WakeLatencyBound`]).

use rustix::mm::MlockAllFlags;
use rustix::thread::CpuSet;
use serde::{Deserialize, Serialize};

/// The `[os]` table a child may find in its configuration.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OsOptions {
    /// CPUs the process may run on; empty: any.
    pub cpus: Vec<usize>,
    /// SCHED_FIFO priority (1 to 99); `None`: the normal scheduler.
    pub priority: Option<i32>,
    /// Lock all current and future memory into RAM (no page faults on the control path).
    pub lock_memory: bool,
    /// Niceness for the normal scheduler (-20 to 19; higher yields the CPU to others); `None`:
    /// unchanged. The logger runs nicer than the control loop by default.
    pub nice: Option<i32>,
    /// SCHED_BATCH instead of the normal scheduler (not with `priority`): a woken process does
    /// not preempt the one that woke it, which runs on until it waits. For a lockstep loop on
    /// one CPU that is one context switch per hand-over instead of two.
    pub batch: bool,
}

/// Highest SCHED_FIFO priority Linux accepts.
pub const MAX_FIFO_PRIORITY: i32 = 99;

impl OsOptions {
    /// Checks the values without applying them.
    pub fn validate(&self) -> Result<(), String> {
        let cpus = available_cpus();
        if let Some(cpu) = self.cpus.iter().find(|c| **c >= cpus) {
            return Err(format!(
                "cpu {cpu} does not exist (this machine has {cpus})"
            ));
        }
        if let Some(p) = self
            .priority
            .filter(|p| !(1..=MAX_FIFO_PRIORITY).contains(p))
        {
            return Err(format!("priority {p} is outside 1..={MAX_FIFO_PRIORITY}"));
        }
        if let Some(n) = self.nice.filter(|n| !(-20..=19).contains(n)) {
            return Err(format!("nice {n} is outside -20..=19"));
        }
        if self.batch && self.priority.is_some() {
            return Err("batch and priority exclude each other (SCHED_BATCH or SCHED_FIFO)".into());
        }
        Ok(())
    }

    /// Applies the settings to the calling process. What the system refuses (SCHED_FIFO or
    /// mlockall without the privilege) is returned as warnings and the process goes on with
    /// normal settings; an affinity that cannot be set is an error.
    pub fn apply(&self) -> Result<Vec<String>, String> {
        let mut warnings = Vec::new();
        if !self.cpus.is_empty() {
            // Indices below the CPUs the machine has, which `validate` checked.
            let mut set = CpuSet::new();
            for cpu in &self.cpus {
                set.set(*cpu);
            }
            if let Err(e) = rustix::thread::sched_setaffinity(None, &set) {
                return Err(format!("CPU affinity {:?}: {e}", self.cpus));
            }
        }
        if let Some(priority) = self.priority {
            let param = libc::sched_param {
                sched_priority: priority,
            };
            // SAFETY: sched_setscheduler on the calling process with a valid parameter.
            if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
                warnings.push(format!(
                    "SCHED_FIFO priority {priority} refused ({}); running at normal priority",
                    std::io::Error::last_os_error()
                ));
            }
        }
        if self.batch && self.priority.is_none() {
            let param = libc::sched_param { sched_priority: 0 };
            // SAFETY: sched_setscheduler on the calling process with a valid parameter.
            if unsafe { libc::sched_setscheduler(0, libc::SCHED_BATCH, &param) } != 0 {
                warnings.push(format!(
                    "SCHED_BATCH refused ({}); running with the normal scheduler",
                    std::io::Error::last_os_error()
                ));
            }
        }
        if let Some(nice) = self.nice {
            if let Err(e) = rustix::process::setpriority_process(None, nice) {
                warnings.push(format!(
                    "nice {nice} refused ({e}); running at the default niceness"
                ));
            }
        }
        if self.lock_memory {
            if let Err(e) = rustix::mm::mlockall(MlockAllFlags::CURRENT | MlockAllFlags::FUTURE) {
                warnings.push(format!("locking memory refused ({e}); memory may be paged"));
            }
        }
        Ok(warnings)
    }
}

/// Whether this process may use SCHED_FIFO: tried once on a short-lived thread (a policy is
/// per thread), so the caller's own scheduling never changes.
pub fn fifo_permitted() -> bool {
    static PERMITTED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *PERMITTED.get_or_init(|| {
        std::thread::spawn(|| {
            let param = libc::sched_param { sched_priority: 1 };
            // SAFETY: sets the policy of the calling thread only (pid 0), which ends right after.
            unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 }
        })
        .join()
        .unwrap_or(false)
    })
}

/// The kernel's interface for a process's bound on how long an idle CPU may take to wake
/// (PM QoS `cpu_dma_latency`).
pub const CPU_WAKE_LATENCY_DEVICE: &str = "/dev/cpu_dma_latency";

/// A bound on how long an idle CPU may take to wake, in force while this value lives: the
/// kernel keeps it for as long as the file stays open and drops it when the file closes,
/// however the process ends, so a killed holder leaves nothing behind. With a bound of 0 the
/// idle CPUs poll instead of entering a sleep state; a wake-up then costs no exit from one (in
/// a virtual machine, no exit to the hypervisor), and an idle CPU its full power.
#[derive(Debug)]
pub struct WakeLatencyBound {
    _file: std::fs::File,
}

impl WakeLatencyBound {
    /// Asks that idle CPUs wake within `max_us` microseconds (at most `i32::MAX`), until the
    /// returned value is dropped. Fails without the privilege to open the device.
    pub fn hold(max_us: u32) -> std::io::Result<WakeLatencyBound> {
        use std::io::Write;
        let value = i32::try_from(max_us).map_err(|_| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("a wake-up latency bound of {max_us} us is beyond i32"),
            )
        })?;
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(CPU_WAKE_LATENCY_DEVICE)?;
        // The device takes the bound as a binary 32-bit integer in the machine's byte order.
        file.write_all(&value.to_ne_bytes())?;
        Ok(WakeLatencyBound { _file: file })
    }
}

/// The bound in force on the machine: the tightest that any process holds, µs (the kernel's
/// default, about 2,000 s, when none does).
pub fn cpu_wake_latency_us() -> std::io::Result<u32> {
    use std::io::Read;
    let mut bytes = [0u8; 4];
    std::fs::File::open(CPU_WAKE_LATENCY_DEVICE)?.read_exact(&mut bytes)?;
    Ok(u32::try_from(i32::from_ne_bytes(bytes)).unwrap_or(0))
}

/// The CPUs this process may run on (its affinity mask, which a cpuset or `taskset` narrows),
/// in ascending order; every configured CPU when the mask cannot be read.
pub fn allowed_cpus() -> Vec<usize> {
    let limit = available_cpus().min(CpuSet::MAX_CPU);
    match rustix::thread::sched_getaffinity(None) {
        Ok(set) => (0..limit).filter(|cpu| set.is_set(*cpu)).collect(),
        Err(_) => (0..limit).collect(),
    }
}

/// The number of CPUs the system has configured.
pub fn available_cpus() -> usize {
    // SAFETY: sysconf takes a name and returns a number.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_CONF) };
    usize::try_from(n).unwrap_or(1).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(options: OsOptions, valid: bool) {
        assert_eq!(options.validate().is_ok(), valid, "{options:?}");
    }

    #[test]
    fn validation() {
        check(OsOptions::default(), true);
        check(
            OsOptions {
                cpus: vec![0],
                priority: Some(50),
                lock_memory: true,
                nice: Some(5),
                batch: false,
            },
            true,
        );
        check(
            OsOptions {
                batch: true,
                nice: Some(5),
                ..OsOptions::default()
            },
            true,
        );
        check(
            OsOptions {
                batch: true,
                priority: Some(50),
                ..OsOptions::default()
            },
            false,
        );
        check(
            OsOptions {
                nice: Some(25),
                ..OsOptions::default()
            },
            false,
        );
        check(
            OsOptions {
                cpus: vec![4096],
                ..OsOptions::default()
            },
            false,
        );
        check(
            OsOptions {
                priority: Some(0),
                ..OsOptions::default()
            },
            false,
        );
        check(
            OsOptions {
                priority: Some(100),
                ..OsOptions::default()
            },
            false,
        );
    }

    #[test]
    fn affinity_applies_and_refusals_are_warnings() {
        // Pinning to CPU 0 works anywhere; SCHED_FIFO either works or is reported.
        let warnings = OsOptions {
            cpus: vec![0],
            priority: Some(1),
            lock_memory: false,
            nice: None,
            batch: false,
        }
        .apply()
        .expect("affinity to cpu 0");
        assert!(warnings.len() <= 1, "{warnings:?}");
        // Back to normal so the other tests run as before.
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: as above.
        unsafe { libc::sched_setscheduler(0, libc::SCHED_OTHER, &param) };
        let all: Vec<usize> = (0..available_cpus()).collect();
        OsOptions {
            cpus: all,
            ..OsOptions::default()
        }
        .apply()
        .expect("all cpus");
    }

    #[test]
    fn a_wake_latency_bound_holds_while_it_lives() {
        // Either the device takes the bound, and the machine's bound is at most it while it is
        // held (another holder may ask for less), or opening it is refused for want of the
        // privilege.
        match WakeLatencyBound::hold(0) {
            Ok(bound) => {
                assert_eq!(cpu_wake_latency_us().expect("read the bound"), 0);
                drop(bound);
            }
            Err(e) => assert!(
                matches!(
                    e.kind(),
                    std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::NotFound
                ),
                "{e}"
            ),
        }
        let beyond = WakeLatencyBound::hold(u32::MAX).expect_err("beyond i32");
        assert_eq!(beyond.kind(), std::io::ErrorKind::InvalidInput);
    }

    #[test]
    fn allowed_cpus_follow_the_affinity_mask() {
        // On a thread of its own: the mask is the calling thread's.
        std::thread::spawn(|| {
            let all = allowed_cpus();
            let last = *all.last().expect("at least one CPU");
            assert!(all.windows(2).all(|w| w[0] < w[1]), "{all:?}");
            OsOptions {
                cpus: vec![last],
                ..OsOptions::default()
            }
            .apply()
            .expect("affinity to an allowed CPU");
            assert_eq!(allowed_cpus(), vec![last]);
        })
        .join()
        .expect("the thread's checks");
    }

    #[test]
    fn batch_scheduling_applies_to_the_calling_thread() {
        // On a thread of its own, so the test harness's threads keep their policy.
        let policy = std::thread::spawn(|| {
            let warnings = OsOptions {
                batch: true,
                ..OsOptions::default()
            }
            .apply()
            .expect("no affinity to refuse");
            assert!(warnings.is_empty(), "{warnings:?}");
            // SAFETY: queries the calling thread's policy.
            unsafe { libc::sched_getscheduler(0) }
        })
        .join()
        .expect("thread");
        assert_eq!(policy, libc::SCHED_BATCH);
    }
}
