//! The one crate that knows iceoryx2: everything the processes of a run share.
//!
//! A [`RunId`] isolates a run: it derives the iceoryx2 [`iceoryx2::config::Config`] (file prefix
//! and root folder) so two runs on one machine never see each other, and [`cleanup_run`] removes
//! whatever a run left in `/dev/shm` and the iceoryx2 root, killed processes included. A
//! [`Node`] is one process's membership in a run: [`Node::publisher`] opens a topic of
//! `ipc-types` as its only publisher ([`Output`]), [`Node::subscriber`] as a reader ([`Input`]);
//! both come with the topic's event service so that readers sleep until a sample arrives.
//! [`wait_any`] blocks on several inputs at once. The runtime holds the loop of each kind of
//! process, its decisions a pure type tested step by step: [`run_stage`] is the cycle loop of a
//! stage that combines two inputs of the same cycle into one output ([`StageCycles`]),
//! [`run_clock`] the loop of the run's clock, which opens each cycle and closes it with its
//! command ([`ClockStage`] is what the clock adds, [`ClockCycles`] the decisions), and
//! [`run_observer`] the loop of an observer, which reads on a poll ([`Observer`],
//! [`ObserverPasses`]); [`Taps`] reads every topic of a run for one. [`child_main`] is the
//! start-up and shut-down every child process shares (arguments, configuration on standard
//! input, signals, exit codes, and the [`ProcessSettings`] of its `[process]` table: CPU
//! affinity, SCHED_FIFO, locked memory, input timeout, delivery policy). [`WakeLatencyBound`]
//! keeps idle CPUs quick to wake while a real-time run lasts. [`build_id!`] and
//! [`build_id_of`] give every executable of a build the identity of its sources, so a
//! supervisor starts only executables of its own build.

mod build_id;
mod child;
mod children;
mod clock;
mod clock_stage;
mod error;
mod node;
mod observer;
mod pingpong;
mod run;
mod signals;
mod stage;
mod taps;
mod wait;

/// A process's OS settings, which the runtime applies at start-up (`auv-os`).
pub use auv_os::{
    allowed_cpus, available_cpus, cpu_wake_latency_us, fifo_permitted, Delivery, FaultEffect,
    InjectedFault, OsOptions, ProcessSettings, WakeLatencyBound, CPU_WAKE_LATENCY_DEVICE,
    MAX_FIFO_PRIORITY,
};
pub use build_id::{build_id_bytes, build_id_of, BuildId, BUILD_ID_LEN, BUILD_ID_SECTION};
pub use child::{
    child_main, init_tracing, parse_config, ChildArgs, ExitStatus, EXIT_CONFIG, EXIT_FAILURE,
    MULTI_CALL_COMMAND, PROCESS_TABLE,
};
pub use children::{describe, per_process_supervisor, ChildProcess, Programs};
pub use clock::{monotonic_ns, realtime_minus_monotonic_ns};
pub use clock_stage::{
    run_clock, ClockCycles, ClockInputs, ClockPace, ClockStage, ClockStep, ClockWait, CycleEnd,
};
pub use error::RuntimeError;
pub use node::{observer_behind, Input, Node, Output, Services};
pub use observer::{run_observer, Observed, Observer, ObserverPass, ObserverPasses, ObserverStep};
pub use pingpong::{FloorEnd, FloorRole, FloorWait, PING_SERVICE, PONG_SERVICE};
pub use run::{
    claim_run, cleanup_run, ensure_iceoryx_root, iceoryx_config, iceoryx_root, iceoryx_root_of,
    restrict_to_owner, run_is_alive, sweep_stale_runs, CleanupReport, RootError, RunId, RunIdError,
};
pub use signals::{install_stop_handlers, request_stop, stop_requested, stop_signal};
pub use stage::{apply_fault, run_stage, Control, StageCycles, StageInputs, StageStep};
pub use taps::{TapSink, Taps};
pub use wait::{
    sleep_until, wait_any, wait_any_through_stop, wait_any_until, WaitOutcome, Wakeable,
};

#[cfg(test)]
mod tests;
