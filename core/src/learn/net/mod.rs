//! The Q-network: a statically sized f32 convolutional network with forward, backward,
//! the TD loss and optimizers, in buffers whose sizes are known at compile time.
//!
//! Two architectures ([`Nips2013`], the paper's, and [`Nature2015`]) share one
//! implementation; an architecture is a set of constants ([`Arch::LAYOUT`]), and the
//! buffer sizes are const generic parameters that the aliases ([`Nips2013Trainer`], ...)
//! fill in, checked against the architecture at compile time.
//!
//! Memory, in the llm.c style:
//!
//! - [`Params`]: one flat `[f32; P]` in PyTorch's order and layouts (`conv1.weight`
//!   OIHW, `conv1.bias`, ..., `fc.weight` `[out, in]`, `fc.bias`, `out.weight`,
//!   `out.bias`), the output layer sized for [`MAX_ACTIONS`] rows of which the first
//!   `n_actions` are used. Gradients and optimizer moments share this layout, so a
//!   target-network copy and an optimizer step are single loops.
//! - [`Workspace`]: what one thread needs to run forward and backward on up to
//!   [`MAX_BATCH`] samples: its own gradient buffer, one flat memory seen as named
//!   activations, gradients and scratch ([`workspace`], laid out by [`Layout`]), and the
//!   GEMM packing buffers.
//! - [`Trainer`]: online and target parameters, the optimizer moments, one workspace.
//! - [`Policy`]: parameters and one workspace, to act with (evaluation, play, inference).
//!
//! The pieces live in [`params`] (parameters, initialisation, safetensors), [`td`] (TD
//! targets and loss), [`workspace`] (forward and backward), [`trainer`] (the update),
//! [`layers`] (the layer pairs), [`optim`] (the optimizers) and [`gemm`] (the matrix
//! multiply and its kernels).
//!
//! `core::mem::size_of` of the trainer is all the memory it uses (64-bit targets):
//!
//! | | parameters | `size_of` trainer | `size_of` workspace | `size_of` f32-only workspace |
//! |---|---|---|---|---|
//! | [`Nips2013Trainer`] | 680,770 | 36,470,696 | 25,578,312 | 7,718,216 |
//! | [`Nature2015Trainer`] | 1,693,362 | 76,399,976 | 49,306,120 | 15,713,544 |
//!
//! (online + target + two moments + the workspace's gradient, activations and their
//! gradients for 32 samples, regrouped conv weights, and for each of the [`LANES`]
//! threads an f32 pass may use one sample's convolution scratch, a conv weight gradient
//! and 1.1 MB of GEMM packing buffers; a workspace that can run in bf16 adds the buffers
//! of [`mixed`], sized for 32 samples). They are too big for a default stack: put them in
//! a `static` or on the heap.
//!
//! Threads: a host hands the workspace a [`Parallel`] pool ([`Workspace::set_parallel`])
//! and both precisions split every layer's products over it, and [`Trainer::apply`] the
//! optimizer step; no sum is split, so a run gives the same bits on any number of
//! threads. [`Workspace::td_gradient`] can also compute the gradient of a range of the
//! minibatch (scaled as part of the whole mean).

pub mod arch;
pub mod bf16;
pub mod gemm;
pub mod layers;
pub mod mixed;
pub mod optim;
pub mod parallel;
pub mod params;
pub mod policy;
pub mod safetensors;
mod simd;
pub mod td;
pub mod trainer;
pub mod workspace;

use core::fmt;

pub use arch::{
    Arch, ArchKind, Conv, LANES, Layout, MAX_ACTIONS, MAX_BATCH, Nature2015, Nips2013, STATE_LEN,
};
pub use bf16::Bf16Kernel;
pub use gemm::{GemmScratch, Kernel};
pub use optim::Optimizer;
pub use parallel::Parallel;
pub use params::{Params, TensorSpec, tensor_specs};
pub use policy::Policy;
pub use td::{Batch, Loss, TargetMode, TdConfig};
pub use trainer::{TrainConfig, Trainer};
pub use workspace::{Precision, Workspace};

/// Parameters of the paper's network.
pub type Nips2013Params = Params<Nips2013, { Nips2013::PARAMS }>;
/// Parameters of the Nature network.
pub type Nature2015Params = Params<Nature2015, { Nature2015::PARAMS }>;
/// A worker of the paper's network (either precision).
pub type Nips2013Workspace = Workspace<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
/// A worker of the Nature network (either precision).
pub type Nature2015Workspace =
    Workspace<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>;
/// A worker of the paper's network that runs in f32 only (less than half the memory).
pub type Nips2013F32Workspace =
    Workspace<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH_F32 }>;
/// A worker of the Nature network that runs in f32 only.
pub type Nature2015F32Workspace =
    Workspace<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH_F32 }>;
/// A network to act with, the paper's (either precision).
pub type Nips2013Policy = Policy<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
/// A network to act with, Nature's (either precision).
pub type Nature2015Policy = Policy<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>;
/// The trainer of the paper's network.
pub type Nips2013Trainer = Trainer<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
/// The trainer of the Nature network.
pub type Nature2015Trainer = Trainer<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>;

/// What can go wrong with input handed to the network.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NetError {
    /// The action count is not in `1..=18`.
    BadActionCount(usize),
    /// More than [`MAX_BATCH`] samples.
    BatchTooLarge(usize),
    /// The fields of a minibatch have different lengths.
    BatchMismatch,
    /// A states slice whose length is not a whole number of `[4, 84, 84]` states.
    BadStatesLength(usize),
    /// An action index `>= n_actions` at this position of the minibatch.
    BadAction { index: usize, action: u8 },
    /// A sample range outside the minibatch.
    BadRange,
    /// Two networks with different action counts.
    ActionCountMismatch,
    /// bf16 asked of a workspace sized for f32 only.
    NoRoomForBf16,
}

impl fmt::Display for NetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            NetError::BadActionCount(n) => {
                write!(f, "action count {n} is not in 1..={MAX_ACTIONS}")
            }
            NetError::BatchTooLarge(n) => {
                write!(
                    f,
                    "minibatch of {n} samples exceeds the maximum {MAX_BATCH}"
                )
            }
            NetError::BatchMismatch => write!(f, "minibatch fields have different lengths"),
            NetError::BadStatesLength(n) => write!(
                f,
                "states buffer of {n} bytes is not a whole number of {STATE_LEN}-byte states"
            ),
            NetError::BadAction { index, action } => {
                write!(f, "sample {index}: action {action} is out of range")
            }
            NetError::BadRange => write!(f, "sample range is outside the minibatch"),
            NetError::ActionCountMismatch => {
                write!(f, "online and target networks have different action counts")
            }
            NetError::NoRoomForBf16 => {
                write!(
                    f,
                    "this workspace is sized for f32 only and cannot run in bf16"
                )
            }
        }
    }
}

impl core::error::Error for NetError {}

/// Whether the core's tests may run the AMX kernels (asks the OS, as a host would).
#[cfg(test)]
pub(crate) fn amx_permitted_in_tests() -> bool {
    #[cfg(all(target_arch = "x86_64", target_os = "linux"))]
    {
        simd::request_amx_for_tests()
    }
    #[cfg(not(all(target_arch = "x86_64", target_os = "linux")))]
    {
        false
    }
}

#[cfg(test)]
mod in_place_tests;
#[cfg(test)]
mod tests;
