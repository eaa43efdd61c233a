//! Start-up and shut-down shared by every child process.

use crate::node::Node;
use crate::run::RunId;
use ipc_types::ProcessKind;
use serde::de::DeserializeOwned;
use std::io::Read;
use std::process::ExitCode;

/// Exit code of a child that failed at run time.
pub const EXIT_FAILURE: u8 = 1;
/// Exit code of a child whose arguments or configuration were refused.
pub const EXIT_CONFIG: u8 = 2;

/// How a child ended, as its `main` reports it.
pub type ExitStatus = ExitCode;

/// What a child is started with: `--run-id ID [--parent-pid PID]`. Its configuration (the
/// TOML of its own section of the launch file) comes on standard input.
#[derive(Debug, Clone, PartialEq)]
pub struct ChildArgs {
    pub run_id: RunId,
    /// The supervisor's pid: the child ends when its parent does.
    pub parent_pid: Option<i32>,
}

impl ChildArgs {
    pub fn parse(args: impl IntoIterator<Item = String>) -> Result<ChildArgs, String> {
        let mut run_id = None;
        let mut parent_pid = None;
        let mut args = args.into_iter();
        while let Some(arg) = args.next() {
            let mut value = || args.next().ok_or(format!("{arg} needs a value"));
            match arg.as_str() {
                "--run-id" => {
                    run_id = Some(RunId::new(&value()?).map_err(|e| e.to_string())?);
                }
                "--parent-pid" => {
                    let v = value()?;
                    parent_pid = Some(v.parse().map_err(|_| format!("bad --parent-pid {v}"))?);
                }
                other => return Err(format!("unknown argument `{other}`")),
            }
        }
        Ok(ChildArgs {
            run_id: run_id.ok_or("--run-id is required")?,
            parent_pid,
        })
    }
}

/// Makes the kernel send SIGTERM to this process when its parent dies, and ends at once if the
/// parent is already gone.
fn follow_parent(parent_pid: i32) -> Result<(), String> {
    use rustix::process::{getppid, set_parent_process_death_signal, Pid, Signal};
    set_parent_process_death_signal(Some(Signal::TERM)).map_err(|e| format!("prctl: {e}"))?;
    // No parent pid (0): a parent outside this process's pid namespace.
    if Pid::as_raw(getppid()) != parent_pid {
        return Err("the supervisor is gone".to_string());
    }
    Ok(())
}

/// The child's own arguments: after the program name, or after `child NAME` when the `auv`
/// command runs the process (`auv child plant --run-id ...`).
fn process_args() -> Vec<String> {
    let args: Vec<String> = std::env::args().collect();
    let skip = if args.get(1).map(String::as_str) == Some(MULTI_CALL_COMMAND) {
        3
    } else {
        1
    };
    args.into_iter().skip(skip).collect()
}

/// The `auv` subcommand that runs one process of the stack.
pub const MULTI_CALL_COMMAND: &str = "child";

/// Names the process (as `ps` and `top` show it) after its role, so the processes of a run can
/// be told apart even when one executable plays every role.
fn name_thread(name: &str) {
    let mut bytes = [0u8; 16];
    let len = name.len().min(15);
    bytes[..len].copy_from_slice(&name.as_bytes()[..len]);
    // The last byte stays NUL, so the name ends at the first NUL within the 16 bytes.
    if let Ok(name) = std::ffi::CStr::from_bytes_until_nul(&bytes) {
        let _ = rustix::thread::set_name(name);
    }
}

/// Sets up logging to standard error, filtered by `RUST_LOG` (default: warnings).
pub fn init_tracing() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}

/// Splits a child's configuration into its optional `[os]` table and the rest, the process's
/// own configuration `C`.
pub fn parse_config<C: DeserializeOwned>(
    text: &str,
) -> Result<(C, crate::ProcessSettings), String> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let os = match table.remove(PROCESS_TABLE) {
        Some(value) => value
            .try_into()
            .map_err(|e: toml::de::Error| format!("[{PROCESS_TABLE}]: {e}"))?,
        None => crate::ProcessSettings::default(),
    };
    let config = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())?;
    Ok((config, os))
}

pub use auv_os::PROCESS_TABLE;

/// The `main` of every child: parses the arguments, reads the configuration `C` from standard
/// input, applies its `[process]` table ([`crate::ProcessSettings`]), joins the run and calls `body` until it returns. Maps every failure to a one-line
/// message on standard error and an exit code ([`EXIT_CONFIG`] or [`EXIT_FAILURE`]).
pub fn child_main<C: DeserializeOwned>(
    process: ProcessKind,
    body: impl FnOnce(&Node, C) -> anyhow::Result<()>,
) -> ExitCode {
    init_tracing();
    let program = process.binary();
    let fail = |code: u8, message: String| {
        eprintln!("{program}: {message}");
        ExitCode::from(code)
    };
    name_thread(program);
    let args = match ChildArgs::parse(process_args()) {
        Ok(args) => args,
        Err(e) => {
            return fail(
                EXIT_CONFIG,
                format!("{e} (usage: {program} --run-id ID [--parent-pid PID] < config.toml)"),
            )
        }
    };
    // A child joins a run its supervisor set up; started by hand for no run, it would create
    // the run's iceoryx2 files and leave them.
    if !crate::run::run_is_alive(&args.run_id) {
        return fail(
            EXIT_CONFIG,
            format!(
                "no run `{}` of this user is alive on this machine (a process joins a run \
                 its supervisor, `auv run` or `auv replay`, has started)",
                args.run_id
            ),
        );
    }
    if let Some(parent) = args.parent_pid {
        if let Err(e) = follow_parent(parent) {
            return fail(EXIT_FAILURE, e);
        }
    }
    if let Err(e) = crate::signals::install_stop_handlers() {
        return fail(EXIT_FAILURE, format!("signal handlers: {e}"));
    }
    let mut text = String::new();
    if let Err(e) = std::io::stdin().read_to_string(&mut text) {
        return fail(
            EXIT_CONFIG,
            format!("reading the configuration from stdin: {e}"),
        );
    }
    let (config, settings): (C, crate::ProcessSettings) = match parse_config(&text) {
        Ok(c) => c,
        Err(e) => return fail(EXIT_CONFIG, format!("configuration on stdin: {e}")),
    };
    match settings.validate().and_then(|()| settings.os.apply()) {
        Ok(warnings) => {
            for warning in warnings {
                eprintln!("{program}: warning: {warning}");
            }
        }
        Err(e) => return fail(EXIT_CONFIG, e),
    }
    let node = match Node::with_settings(process, &args.run_id, settings) {
        Ok(n) => n,
        Err(e) => return fail(EXIT_FAILURE, e.to_string()),
    };
    match body(&node, config) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(EXIT_FAILURE, format!("{e:#}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(args: &[&str], expected: Result<(&str, Option<i32>), &str>) {
        let got = ChildArgs::parse(args.iter().map(|s| s.to_string()));
        let got = got
            .as_ref()
            .map(|a| (a.run_id.as_str(), a.parent_pid))
            .map_err(String::as_str);
        assert_eq!(got, expected, "{args:?}");
    }

    #[test]
    fn arguments() {
        check(&["--run-id", "r1"], Ok(("r1", None)));
        check(
            &["--run-id", "r1", "--parent-pid", "42"],
            Ok(("r1", Some(42))),
        );
        check(&[], Err("--run-id is required"));
        check(&["--run-id"], Err("--run-id needs a value"));
        check(
            &["--parent-pid", "x", "--run-id", "r"],
            Err("bad --parent-pid x"),
        );
        check(&["--verbose"], Err("unknown argument `--verbose`"));
    }
}
