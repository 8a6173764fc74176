//! Learning: the paper's Algorithm 1 on top of the ALE layer.
//!
//! - [`preprocess`]: phi (greyscale, down-sample, crop, stack of 4).
//! - [`replay`]: the replay memory D over storage the caller provides.
//! - [`net`]: the Q-network (forward, backward, TD loss, optimizers, safetensors).
//! - [`agent`]: epsilon-greedy deep Q-learning, its presets and its evaluation.

pub mod agent;
pub mod net;
pub mod preprocess;
pub mod replay;
