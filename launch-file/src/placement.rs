//! Where the processes run: the `[realtime]` section's operating-system settings per process,
//! the automatic placement, and what it needs to know of the [`Machine`].

use crate::ClockMode;
use serde::{Deserialize, Serialize};

/// The `[realtime]` section: operating-system settings for onboard deployment, per process
/// (`[realtime.plant]`, `[realtime.sonar]`, ...). Each has `cpus` (affinity), `priority`
/// (SCHED_FIFO, 1 to 99; refused without the privilege, with a warning) and `lock_memory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RealtimeSettings {
    /// Place the processes on the machine's CPUs unless their own table says otherwise: the
    /// control loop (plant, sonar, planner, autopilot) shares one CPU, where a hand-over from
    /// one stage to the next wakes a process on the same core (microseconds, against tens of
    /// microseconds across cores), and the observers (logger and supervisor) take another. In
    /// real time the loop has the first CPU the run may use and the observers the last, the
    /// logger runs nicer so compressing a chunk never delays a cycle, and the loop runs
    /// SCHED_FIFO where permitted. In lockstep the loop has a CPU that no other lockstep run
    /// holds (none free: nothing is pinned) and the observers the others. Needs two CPUs.
    pub auto_placement: bool,
    /// While a real-time run lasts, the machine's idle CPUs poll instead of sleeping, so the
    /// first process of a cycle does not wait for its CPU to leave a sleep state (in a virtual
    /// machine, an exit to the hypervisor) and finds its caches as it left them. The
    /// supervisor holds the request (`/dev/cpu_dma_latency` at 0) for the run; the kernel drops
    /// it when the supervisor exits, however it ends. Costs the idle CPUs' power; refused
    /// without the privilege, with a warning. No effect in lockstep, where no CPU of the loop
    /// idles.
    pub idle_poll: bool,
    pub plant: auv_os::OsOptions,
    pub sonar: auv_os::OsOptions,
    pub planner: auv_os::OsOptions,
    pub autopilot: auv_os::OsOptions,
    pub logger: auv_os::OsOptions,
}

impl Default for RealtimeSettings {
    fn default() -> Self {
        RealtimeSettings {
            auto_placement: true,
            idle_poll: true,
            plant: Default::default(),
            sonar: Default::default(),
            planner: Default::default(),
            autopilot: Default::default(),
            logger: Default::default(),
        }
    }
}

/// The SCHED_FIFO priority of the control loop's processes under automatic placement: one
/// priority for all four, as they hand over to each other and never run at once; in the
/// middle of the range, below the kernel's own real-time threads.
pub const AUTO_FIFO_PRIORITY: i32 = 50;

/// How much nicer than the control loop the logger runs under automatic placement.
pub(crate) const LOGGER_NICE: i32 = 10;

impl RealtimeSettings {
    /// The settings of `process` as the launch file gives them.
    pub fn of(&self, process: ipc_types::ProcessKind) -> &auv_os::OsOptions {
        use ipc_types::ProcessKind as P;
        match process {
            P::Plant => &self.plant,
            P::Sonar => &self.sonar,
            P::Planner => &self.planner,
            P::Autopilot => &self.autopilot,
            P::Logger | P::Supervisor => &self.logger,
        }
    }

    /// Whether a run on `machine` with this clock claims a CPU for its loop
    /// (the supervisor's `CpuClaim`): a lockstep run under automatic placement with two CPUs
    /// or more.
    pub fn claims_loop_cpu(&self, machine: &Machine, clock: ClockMode) -> bool {
        clock == ClockMode::Lockstep && self.auto_placement && machine.cpus.len() >= 2
    }

    /// Whether a run with this clock keeps the idle CPUs polling while it lasts.
    pub fn holds_idle_poll(&self, clock: ClockMode) -> bool {
        self.idle_poll && clock == ClockMode::Realtime
    }

    /// The settings `process` runs with on `machine`: [`RealtimeSettings::of`] with the
    /// automatic placement filled in; where this user may use SCHED_FIFO the control loop of a
    /// real-time run also runs at [`AUTO_FIFO_PRIORITY`], so no ordinary process on its CPU can
    /// delay a cycle. A lockstep run's loop goes on the CPU the run claimed, if any, and its
    /// observers on the other CPUs.
    pub fn placed(
        &self,
        process: ipc_types::ProcessKind,
        machine: &Machine,
        clock: ClockMode,
    ) -> auv_os::OsOptions {
        use ipc_types::ProcessKind as P;
        let mut options = match process {
            // The supervisor has no table of its own.
            P::Supervisor => auv_os::OsOptions::default(),
            _ => self.of(process).clone(),
        };
        let cpus = &machine.cpus;
        let (Some(&first), Some(&last)) = (cpus.first(), cpus.last()) else {
            return options;
        };
        if !self.auto_placement || cpus.len() < 2 || !options.cpus.is_empty() {
            return options;
        }
        // A lockstep loop goes on the CPU its run claimed (see `cpu_claim`), its observers on
        // the others; without a claim (every CPU is another run's) nothing is pinned.
        if clock != ClockMode::Realtime {
            if let Some(cpu) = machine.lockstep_loop_cpu.filter(|c| cpus.contains(c)) {
                options.cpus = match process {
                    P::Logger | P::Supervisor => {
                        cpus.iter().copied().filter(|c| *c != cpu).collect()
                    }
                    _ => vec![cpu],
                };
            }
            return options;
        }
        match process {
            P::Logger | P::Supervisor => {
                options.cpus = vec![last];
                if process == P::Logger {
                    options.nice = options.nice.or(Some(LOGGER_NICE));
                }
            }
            _ => {
                options.cpus = vec![first];
                if machine.fifo_permitted {
                    options.priority = options.priority.or(Some(AUTO_FIFO_PRIORITY));
                }
            }
        }
        options
    }
}

/// What the automatic placement needs to know of the machine a run goes on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Machine {
    /// The CPUs a run may use (the supervisor's affinity mask), ascending.
    pub cpus: Vec<usize>,
    /// Whether this user may use SCHED_FIFO.
    pub fifo_permitted: bool,
    /// The CPU this run's lockstep loop claimed (the supervisor's `CpuClaim`), if any.
    pub lockstep_loop_cpu: Option<usize>,
}

impl Machine {
    /// This machine.
    pub fn this() -> Machine {
        Machine {
            cpus: auv_os::allowed_cpus(),
            fifo_permitted: auv_os::fifo_permitted(),
            lockstep_loop_cpu: None,
        }
    }
}
