//! What can go wrong in the runtime: [`RuntimeError`].

/// A failure to join a run, open a topic or wait.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    #[error("iceoryx2 set-up failed: {0}")]
    Setup(String),
    #[error("topic `{topic}`: {what}")]
    Topic { topic: String, what: String },
    #[error("waiting failed: {0}")]
    Wait(#[source] std::io::Error),
}
