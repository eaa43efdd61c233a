//! A stop ends a wait that is already asleep: the stop descriptor is in every wait's poll set,
//! so a stop that comes after a wait checked the flag (a signal landing just before the
//! `ppoll`, or handled by another thread) still wakes it. Its own test binary, because the
//! stop is process-wide and sticky.

use auv_runtime::{install_stop_handlers, request_stop, wait_any, WaitOutcome};
use std::sync::mpsc;
use std::time::Duration;

/// How long the asleep wait may take to see the stop before the test calls it lost. Only a
/// bound on a failure: a passing run returns as soon as the stop is raised.
const LOST_AFTER: Duration = Duration::from_secs(20);

#[test]
fn a_stop_wakes_a_wait_that_already_sleeps() {
    install_stop_handlers().expect("handlers");
    let (asleep_tx, asleep_rx) = mpsc::channel();
    let (done_tx, done_rx) = mpsc::channel();
    std::thread::spawn(move || {
        asleep_tx.send(()).expect("main waits");
        // No inputs and no timeout: only the stop can end this wait.
        done_tx.send(wait_any(&[], None)).expect("main waits");
    });
    asleep_rx.recv().expect("the waiter starts");
    // Raised from this thread, so no signal interrupts the waiter's `ppoll`: whether the waiter
    // is already asleep or not yet, only the descriptor can end its wait.
    request_stop();
    let outcome = done_rx
        .recv_timeout(LOST_AFTER)
        .expect("the wait saw the stop");
    assert_eq!(outcome.expect("wait"), WaitOutcome::Stop);
    // Once stopped, every later wait returns at once.
    assert_eq!(wait_any(&[], None).expect("wait"), WaitOutcome::Stop);
}
