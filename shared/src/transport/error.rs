//! The transport's one error type.

/// A transport failure, naming the topic and what iceoryx2 said.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TransportError {
    /// The process could not join the domain.
    #[error("cannot create a node in domain {domain}: {cause}")]
    Node {
        /// The domain.
        domain: String,
        /// iceoryx2's error.
        cause: String,
    },
    /// A service or port could not be opened.
    #[error("cannot open topic {topic}: {cause}")]
    Open {
        /// The topic.
        topic: &'static str,
        /// iceoryx2's error.
        cause: String,
    },
    /// Sending failed.
    #[error("cannot publish on {topic}: {cause}")]
    Publish {
        /// The topic.
        topic: &'static str,
        /// iceoryx2's error.
        cause: String,
    },
    /// Receiving failed.
    #[error("cannot receive on {topic}: {cause}")]
    Receive {
        /// The topic.
        topic: &'static str,
        /// iceoryx2's error.
        cause: String,
    },
    /// The wait loop failed.
    #[error("wait loop failed: {cause}")]
    Wait {
        /// iceoryx2's error.
        cause: String,
    },
}

pub(super) fn open_err(topic: &'static str) -> impl Fn(&dyn core::fmt::Debug) -> TransportError {
    move |e| TransportError::Open {
        topic,
        cause: format!("{e:?}"),
    }
}
