//! The transport floor: one sample bounced between this process and a peer process over raw
//! iceoryx2 (busy-polled or event-driven) and over a Unix domain socket, with both on one core
//! or on two.

use auv_analysis::timing::Distribution;
use auv_runtime::{cleanup_run, monotonic_ns, FloorEnd, FloorRole, FloorWait, OsOptions, RunId};
use ipc_types::{Header, NavState};
use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// The transports of the floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    IceoryxPoll,
    IceoryxEvent,
    UnixSocket,
}

impl Transport {
    pub fn name(self) -> &'static str {
        match self {
            Transport::IceoryxPoll => "iceoryx2 busy-poll",
            Transport::IceoryxEvent => "iceoryx2 event",
            Transport::UnixSocket => "unix socket",
        }
    }

    fn arg(self) -> &'static str {
        match self {
            Transport::IceoryxPoll => "poll",
            Transport::IceoryxEvent => "event",
            Transport::UnixSocket => "uds",
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum FloorError {
    #[error("{0}")]
    Setup(String),
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    #[error("iceoryx2: {0}")]
    Runtime(#[from] auv_runtime::RuntimeError),
}

/// The cycle number of the sample that tells the peer to stop.
const STOP_CYCLE: u64 = u64::MAX;
/// Round trips before the measured ones: caches, page faults, the scheduler's first guesses.
const WARM_UP_ROUNDS: usize = 1000;
/// How long the peer may take to join.
const JOIN_TIMEOUT: Duration = Duration::from_secs(10);

fn pin(cpu: usize) -> Result<(), FloorError> {
    OsOptions {
        cpus: vec![cpu],
        ..OsOptions::default()
    }
    .apply()
    .map(|_| ())
    .map_err(FloorError::Setup)
}

/// Lets this process run on every CPU again.
pub fn unpin() -> Result<(), FloorError> {
    OsOptions {
        cpus: (0..auv_runtime::available_cpus()).collect(),
        ..OsOptions::default()
    }
    .apply()
    .map(|_| ())
    .map_err(FloorError::Setup)
}

fn sample_bytes(sample: &NavState) -> [u8; std::mem::size_of::<NavState>()] {
    // SAFETY: NavState is #[repr(C)] plain old data without padding-sensitive invariants; its
    // bytes are only sent to be read back as a NavState.
    unsafe { std::mem::transmute_copy(sample) }
}

fn sample_from(bytes: &[u8; std::mem::size_of::<NavState>()]) -> NavState {
    // SAFETY: every bit pattern of the bytes is a valid NavState (integers and floats only).
    unsafe { std::mem::transmute_copy(bytes) }
}

/// Measures `rounds` round trips of one [`NavState`] with a peer started from `exe` (`auv
/// bench-peer`), this process on CPU 0 and the peer on CPU 0 (`same_core`) or CPU 1. Returns
/// the one-way latency (half the round trip).
pub fn measure(
    exe: &Path,
    transport: Transport,
    same_core: bool,
    rounds: usize,
) -> Result<Distribution, FloorError> {
    let peer_cpu = if same_core {
        0
    } else {
        1.min(auv_runtime::available_cpus() - 1)
    };
    pin(0)?;
    let result = match transport {
        Transport::UnixSocket => measure_socket(exe, peer_cpu, rounds),
        Transport::IceoryxPoll | Transport::IceoryxEvent => {
            measure_iceoryx(exe, transport, peer_cpu, rounds)
        }
    };
    unpin()?;
    result
}

fn spawn_peer(exe: &Path, transport: Transport, cpu: usize, at: &str) -> Result<Child, FloorError> {
    Ok(Command::new(exe)
        .args(["bench-peer", transport.arg(), at, &cpu.to_string()])
        .stdin(Stdio::null())
        .spawn()?)
}

struct Reaped(Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn measure_iceoryx(
    exe: &Path,
    transport: Transport,
    peer_cpu: usize,
    rounds: usize,
) -> Result<Distribution, FloorError> {
    let wait = if transport == Transport::IceoryxPoll {
        FloorWait::Poll
    } else {
        FloorWait::Event
    };
    let run = RunId::generate();
    let result = (|| {
        let end = FloorEnd::open(&run, FloorRole::Ping, wait)?;
        let _peer = Reaped(spawn_peer(exe, transport, peer_cpu, run.as_str())?);
        let joined = monotonic_ns();
        while !end.connected() {
            if monotonic_ns() - joined > JOIN_TIMEOUT.as_nanos() as u64 {
                return Err(FloorError::Setup("the peer did not join".into()));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut one_way = Vec::with_capacity(rounds);
        let mut sample = NavState::default();
        for round in 0..WARM_UP_ROUNDS + rounds {
            sample.header = Header::new(round as u64, 0.0);
            let sent = monotonic_ns();
            end.send(&sample)?;
            let Some(back) = end.receive()? else {
                return Err(FloorError::Setup("stopped".into()));
            };
            let took = monotonic_ns() - sent;
            if back.header.cycle != round as u64 {
                return Err(FloorError::Setup(format!(
                    "round {round} came back as {}",
                    back.header.cycle
                )));
            }
            if round >= WARM_UP_ROUNDS {
                one_way.push(took / 2);
            }
        }
        sample.header = Header::new(STOP_CYCLE, 0.0);
        end.send(&sample)?;
        Ok(Distribution::of(&mut one_way))
    })();
    let _ = cleanup_run(&run);
    result
}

/// The peer's side (`auv bench-peer TRANSPORT AT CPU`): sends every sample back until the stop
/// sample.
pub fn peer(transport: &str, at: &str, cpu: &str) -> Result<(), FloorError> {
    let cpu: usize = cpu
        .parse()
        .map_err(|_| FloorError::Setup(format!("cpu `{cpu}` is not a number")))?;
    pin(cpu)?;
    match transport {
        "uds" => {
            let mut stream = UnixStream::connect(at)?;
            let mut buffer = [0u8; std::mem::size_of::<NavState>()];
            loop {
                stream.read_exact(&mut buffer)?;
                if sample_from(&buffer).header.cycle == STOP_CYCLE {
                    return Ok(());
                }
                stream.write_all(&buffer)?;
            }
        }
        "poll" | "event" => {
            let wait = if transport == "poll" {
                FloorWait::Poll
            } else {
                FloorWait::Event
            };
            let run = RunId::new(at).map_err(|e| FloorError::Setup(e.to_string()))?;
            let end = FloorEnd::open(&run, FloorRole::Pong, wait)?;
            while let Some(sample) = end.receive()? {
                if sample.header.cycle == STOP_CYCLE {
                    return Ok(());
                }
                end.send(&sample)?;
            }
            Ok(())
        }
        other => Err(FloorError::Setup(format!("unknown transport `{other}`"))),
    }
}

fn measure_socket(exe: &Path, peer_cpu: usize, rounds: usize) -> Result<Distribution, FloorError> {
    let path: PathBuf = std::env::temp_dir().join(format!("auv-bench-{}.sock", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path)?;
    let result = (|| {
        let at = path
            .to_str()
            .ok_or_else(|| FloorError::Setup("socket path".into()))?;
        let _peer = Reaped(spawn_peer(exe, Transport::UnixSocket, peer_cpu, at)?);
        let (mut stream, _) = listener.accept()?;
        let mut one_way = Vec::with_capacity(rounds);
        let mut sample = NavState::default();
        let mut buffer = [0u8; std::mem::size_of::<NavState>()];
        for round in 0..WARM_UP_ROUNDS + rounds {
            sample.header = Header::new(round as u64, 0.0);
            let sent = monotonic_ns();
            stream.write_all(&sample_bytes(&sample))?;
            stream.read_exact(&mut buffer)?;
            let took = monotonic_ns() - sent;
            if round >= WARM_UP_ROUNDS {
                one_way.push(took / 2);
            }
        }
        sample.header = Header::new(STOP_CYCLE, 0.0);
        stream.write_all(&sample_bytes(&sample))?;
        Ok(Distribution::of(&mut one_way))
    })();
    let _ = std::fs::remove_file(&path);
    result
}
