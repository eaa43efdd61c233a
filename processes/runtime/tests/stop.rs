//! A stop ends a wait or a sleep that is already asleep: the stop descriptor is in every wait's
//! poll set, so a stop that comes after a wait checked the flag (a signal landing just before
//! the `ppoll`, or handled by another thread) still wakes it. Its own test binary, because the
//! stop is process-wide and sticky.

use auv_runtime::{
    install_stop_handlers, monotonic_ns, request_stop, sleep_until, wait_any, WaitOutcome,
};
use std::sync::mpsc;
use std::time::Duration;

/// How long the asleep wait may take to see the stop before the test calls it lost. Only a
/// bound on a failure: a passing run returns as soon as the stop is raised.
const LOST_AFTER: Duration = Duration::from_secs(20);

#[test]
fn a_stop_wakes_a_wait_and_a_sleep_that_already_sleep() {
    install_stop_handlers().expect("handlers");
    let (asleep_tx, asleep_rx) = mpsc::channel();
    let (done_tx, done_rx) = mpsc::channel();
    let waiter_asleep = asleep_tx.clone();
    std::thread::spawn(move || {
        waiter_asleep.send(()).expect("main waits");
        // No inputs and no timeout: only the stop can end this wait.
        done_tx.send(wait_any(&[], None)).expect("main waits");
    });
    let (slept_tx, slept_rx) = mpsc::channel();
    std::thread::spawn(move || {
        asleep_tx.send(()).expect("main waits");
        // A real-time cycle's sleep, an hour long: only the stop can end it in time.
        slept_tx
            .send(sleep_until(monotonic_ns() + 3_600_000_000_000))
            .expect("main waits");
    });
    for _ in 0..2 {
        asleep_rx.recv().expect("the waiter and the sleeper start");
    }
    // Raised from this thread, so no signal interrupts the others' `ppoll`: whether they are
    // already asleep or not yet, only the descriptor can end their sleep.
    request_stop();
    let outcome = done_rx
        .recv_timeout(LOST_AFTER)
        .expect("the wait saw the stop");
    assert_eq!(outcome.expect("wait"), WaitOutcome::Stop);
    let slept_to_the_end = slept_rx
        .recv_timeout(LOST_AFTER)
        .expect("the sleep saw the stop");
    assert!(!slept_to_the_end, "a stopped sleep says so");
    // Once stopped, every later wait and sleep returns at once.
    assert_eq!(wait_any(&[], None).expect("wait"), WaitOutcome::Stop);
    assert!(!sleep_until(monotonic_ns() + 3_600_000_000_000));
}
