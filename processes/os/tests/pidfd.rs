//! `pidfd_open`: the descriptor of a running process becomes readable when it ends, and a pid
//! that cannot be one is refused.

use rustix::event::{poll, PollFd, PollFlags, Timespec};
use std::os::fd::AsFd;
use std::time::Duration;

/// Whether `fd` is readable within `timeout`.
fn readable(fd: &impl AsFd, timeout: Duration) -> bool {
    let mut fds = [PollFd::new(fd, PollFlags::IN)];
    let timeout = Timespec::try_from(timeout).expect("a timeout within i64 seconds");
    poll(&mut fds, Some(&timeout)) == Ok(1)
}

#[test]
fn the_descriptor_of_a_process_becomes_readable_when_it_ends() {
    // `cat` with a piped standard input runs until that input closes: alive while the test
    // looks, ended on the test's word.
    let mut child = std::process::Command::new("cat")
        .stdin(std::process::Stdio::piped())
        .spawn()
        .expect("cat starts");
    let fd = auv_os::pidfd_open(child.id()).expect("pidfd of a live child");
    assert!(
        !readable(&fd, Duration::ZERO),
        "readable while the process runs"
    );
    drop(child.stdin.take());
    // Generous: a busy machine may take a while to schedule the exit.
    assert!(
        readable(&fd, Duration::from_secs(60)),
        "not readable after the end"
    );
    child.wait().expect("reaped");
}

#[test]
fn a_pid_that_cannot_be_one_is_refused() {
    for pid in [u32::MAX, i32::MAX as u32 + 1] {
        let error = auv_os::pidfd_open(pid).expect_err("no such pid");
        assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput, "{pid}");
    }
}
