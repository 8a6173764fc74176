//! A network to act with: its parameters and one workspace, nothing of training (no
//! target network, no optimizer moments, no training settings), which is what
//! evaluation, play and inference need. The workspace is the trainer's type, so the same
//! kernels and precisions run; it keeps its gradient buffer and minibatch-sized scratch,
//! since the forward pass uses the same layout for one state or a minibatch.

use super::{Arch, NetError, Params, Precision, Workspace};

/// Parameters and the workspace that runs them.
#[derive(Clone)]
pub struct Policy<A: Arch, const P: usize, const S: usize> {
    pub params: Params<A, P>,
    pub workspace: Workspace<A, P, S>,
}

// `Policy::zeroed`, built where it is to live (`util::in_place`).
crate::in_place! {
    impl[A: Arch, const P: usize, const S: usize] Policy<A, P, S>, (_: ()) {
        zeroed {}
        nested { params = (()), workspace = (()) }
        value {}
    }
}

impl<A: Arch, const P: usize, const S: usize> Policy<A, P, S> {
    /// Zero parameters (no actions until loaded) and a fresh f32 workspace.
    pub const fn zeroed() -> Self {
        Policy {
            params: Params::zeroed(),
            workspace: Workspace::zeroed(),
        }
    }

    /// Chooses the arithmetic of the forward pass (see [`Workspace::set_precision`]).
    pub fn set_precision(&mut self, p: Precision) -> Result<(), NetError> {
        self.workspace.set_precision(p)
    }

    /// Q-values of `states` (`[n, 4, 84, 84]`) into `out` (`n` rows of the action
    /// count); returns `n`.
    pub fn q_values(&mut self, states: &[u8], out: &mut [f32]) -> Result<usize, NetError> {
        self.workspace.q_values(&self.params, states, out)
    }

    /// The greedy action for one state.
    pub fn act(&mut self, state: &[u8]) -> Result<usize, NetError> {
        self.workspace.act(&self.params, state)
    }
}
