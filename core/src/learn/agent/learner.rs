//! The Q-function the agent acts with ([`QPolicy`], implemented by a [`Policy`]) and
//! learns ([`QLearner`], implemented on a [`Trainer`], whose workspace may share each
//! update over the host's threads: [`Workspace::set_parallel`]).

use crate::learn::net::{Arch, Batch, NetError, Params, Policy, Trainer, Workspace};

/// What one minibatch update reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct UpdateStats {
    /// The TD loss, averaged over the minibatch.
    pub td_loss: f32,
    /// Mean of `Q(s, a)` over the minibatch (CleanRL's `losses/q_values`).
    pub mean_q: f32,
}

/// A Q-network the agent can act with: all that evaluation and play need.
pub trait QPolicy {
    /// Outputs of the network (the game's minimal action count).
    fn n_actions(&self) -> usize;
    /// The greedy action for one state `[4, 84, 84]` and its Q-value.
    fn greedy(&mut self, state: &[u8]) -> Result<(usize, f32), NetError>;
    /// `max_a Q(s, a)` of each of `states` (`[n, 4, 84, 84]`, `n <= MAX_BATCH`).
    fn max_q(&mut self, states: &[u8], out: &mut [f32]) -> Result<(), NetError>;
}

/// A Q-network the agent can act with and train.
pub trait QLearner: QPolicy {
    /// One gradient step on a minibatch.
    fn update(&mut self, batch: &Batch<'_>) -> Result<UpdateStats, NetError>;
    /// Copies the online network into the target network.
    fn sync_target(&mut self);
}

/// Sum of `Q(s, a)` over the minibatch after a [`Workspace::td_gradient`] on it (its
/// last forward pass is the online network on the states).
fn taken_q_sum<A: Arch, const P: usize, const S: usize>(
    ws: &Workspace<A, P, S>,
    batch: &Batch<'_>,
    n_actions: usize,
) -> f32 {
    let mut sum = 0.0;
    for (b, &a) in batch.actions.iter().enumerate() {
        if let Some(&v) = ws.last_q(b, n_actions).get(usize::from(a)) {
            sum += v;
        }
    }
    sum
}

/// Greedy action and value with one workspace.
pub fn greedy_with<A: Arch, const P: usize, const S: usize>(
    ws: &mut Workspace<A, P, S>,
    params: &Params<A, P>,
    state: &[u8],
) -> Result<(usize, f32), NetError> {
    let a = ws.act(params, state)?;
    let q = ws.last_q(0, params.n_actions());
    Ok((a, q.get(a).copied().unwrap_or(0.0)))
}

/// `max_a Q` of a batch of states with one workspace.
pub fn max_q_with<A: Arch, const P: usize, const S: usize>(
    ws: &mut Workspace<A, P, S>,
    params: &Params<A, P>,
    states: &[u8],
    out: &mut [f32],
) -> Result<(), NetError> {
    let a = params.n_actions();
    let mut q = [0.0f32; crate::learn::net::MAX_BATCH * crate::learn::net::MAX_ACTIONS];
    let n = ws.q_values(params, states, &mut q)?;
    for (b, o) in out.iter_mut().enumerate().take(n) {
        let row = &q[b * a..(b + 1) * a];
        *o = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    }
    Ok(())
}

/// The learner: a trainer (its configuration holds the optimizer, its workspace the
/// threads).
pub struct NetLearner<'t, A: Arch, const P: usize, const S: usize> {
    pub trainer: &'t mut Trainer<A, P, S>,
}

impl<A: Arch, const P: usize, const S: usize> QPolicy for NetLearner<'_, A, P, S> {
    fn n_actions(&self) -> usize {
        self.trainer.online.n_actions()
    }

    fn greedy(&mut self, state: &[u8]) -> Result<(usize, f32), NetError> {
        let t = &mut *self.trainer;
        greedy_with(&mut t.workspace, &t.online, state)
    }

    fn max_q(&mut self, states: &[u8], out: &mut [f32]) -> Result<(), NetError> {
        let t = &mut *self.trainer;
        max_q_with(&mut t.workspace, &t.online, states, out)
    }
}

impl<A: Arch, const P: usize, const S: usize> QLearner for NetLearner<'_, A, P, S> {
    fn update(&mut self, batch: &Batch<'_>) -> Result<UpdateStats, NetError> {
        let td_loss = self.trainer.update(batch)?;
        let n = batch.actions.len();
        let q = taken_q_sum(
            &self.trainer.workspace,
            batch,
            self.trainer.online.n_actions(),
        );
        Ok(UpdateStats {
            td_loss,
            mean_q: if n > 0 { q / n as f32 } else { 0.0 },
        })
    }

    fn sync_target(&mut self) {
        self.trainer.sync_target();
    }
}

impl<A: Arch, const P: usize, const S: usize> QPolicy for Policy<A, P, S> {
    fn n_actions(&self) -> usize {
        self.params.n_actions()
    }

    fn greedy(&mut self, state: &[u8]) -> Result<(usize, f32), NetError> {
        greedy_with(&mut self.workspace, &self.params, state)
    }

    fn max_q(&mut self, states: &[u8], out: &mut [f32]) -> Result<(), NetError> {
        max_q_with(&mut self.workspace, &self.params, states, out)
    }
}
