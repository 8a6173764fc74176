//! The learner on several threads: each minibatch is split into contiguous slices, one
//! per thread, each slice's gradient computed into its own workspace, and the gradients
//! summed in slice order before the optimizer step. The sum order depends only on the
//! thread count, so a run is repeatable for a given `--threads` (a different count
//! rounds differently).

use dqn_core::learn::agent::learner::{greedy_with, max_q_with, slice_q_sum};
use dqn_core::learn::agent::{QLearner, UpdateStats};
use dqn_core::learn::net::{Arch, Batch, NetError, TdConfig, Trainer, Workspace};

/// A trainer and the extra workspaces of threads 2...
pub struct ThreadedLearner<'t, A: Arch, const P: usize, const S: usize> {
    pub trainer: &'t mut Trainer<A, P, S>,
    pub extra: &'t mut [Box<Workspace<A, P, S>>],
}

impl<A: Arch, const P: usize, const S: usize> ThreadedLearner<'_, A, P, S> {
    /// Threads sharing each update.
    pub fn threads(&self) -> usize {
        self.extra.len() + 1
    }
}

/// Workspaces for `threads - 1` helper threads.
pub fn extra_workspaces<A: Arch, const P: usize, const S: usize>(
    threads: usize,
) -> Vec<Box<Workspace<A, P, S>>> {
    (1..threads.max(1))
        .map(|_| Box::new(Workspace::zeroed()))
        .collect()
}

impl<A: Arch, const P: usize, const S: usize> QLearner for ThreadedLearner<'_, A, P, S> {
    fn n_actions(&self) -> usize {
        self.trainer.online.n_actions()
    }

    fn greedy(&mut self, state: &[u8]) -> Result<(usize, f32), NetError> {
        let (online, _, _, ws) = self.trainer.parts();
        greedy_with(ws, online, state)
    }

    fn max_q(&mut self, states: &[u8], out: &mut [f32]) -> Result<(), NetError> {
        let (online, _, _, ws) = self.trainer.parts();
        max_q_with(ws, online, states, out)
    }

    fn update(&mut self, batch: &Batch<'_>) -> Result<UpdateStats, NetError> {
        let n_actions = self.trainer.online.n_actions();
        let n = batch.validate(n_actions)?;
        let threads = self.threads().min(n.max(1));
        let per = n.div_ceil(threads.max(1));
        let (online, target, td, ws0) = self.trainer.parts();
        let td: TdConfig = *td;
        let extra = &mut self.extra[..threads - 1];
        let (loss, q) = std::thread::scope(|s| {
            let handles: Vec<_> = extra
                .iter_mut()
                .enumerate()
                .map(|(t, ws)| {
                    let range = ((t + 1) * per).min(n)..((t + 2) * per).min(n);
                    s.spawn(move || {
                        let loss = ws.td_gradient(online, target, batch, range.clone(), &td)?;
                        Ok::<_, NetError>((loss, slice_q_sum(ws, batch, range, n_actions)))
                    })
                })
                .collect();
            let r0 = 0..per.min(n);
            let mut loss = ws0.td_gradient(online, target, batch, r0.clone(), &td)?;
            let mut q = slice_q_sum(ws0, batch, r0, n_actions);
            for h in handles {
                let (l, qs) = h.join().expect("a learner thread panicked")?;
                loss += l;
                q += qs;
            }
            Ok::<_, NetError>((loss, q))
        })?;
        let others: Vec<&Workspace<A, P, S>> =
            self.extra[..threads - 1].iter().map(|w| &**w).collect();
        self.trainer.apply(&others);
        Ok(UpdateStats {
            td_loss: loss,
            mean_q: if n > 0 { q / n as f32 } else { 0.0 },
        })
    }

    fn sync_target(&mut self) {
        self.trainer.sync_target();
    }
}
