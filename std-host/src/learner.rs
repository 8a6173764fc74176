//! The learner on several threads: each minibatch is split into contiguous slices, one
//! per thread, each slice's gradient computed into its own workspace, and the gradients
//! summed in slice order before the optimizer step. The sum order depends only on the
//! thread count, so a run is repeatable for a given `--threads` (a different count
//! rounds differently). The slices run on the process's worker pool ([`crate::pool`]).

use dqn_core::learn::agent::learner::{greedy_with, max_q_with, slice_q_sum};
use dqn_core::learn::agent::{QLearner, QPolicy, UpdateStats};
use dqn_core::learn::net::{Arch, Batch, NetError, Precision, TdConfig, Trainer, Workspace};
use dqn_core::util::in_place::boxed;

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

/// Sets `trainer` up for `threads` threads in `precision` and returns the workspaces of
/// the other slices. bf16 shares each layer over the persistent pool (one slice); f32
/// splits the minibatch over workspaces, one per thread. Either way the pool also
/// shares the optimizer step (and the sum of the slices' gradients).
pub fn set_up_threads<A: Arch, const P: usize, const S: usize>(
    trainer: &mut Trainer<A, P, S>,
    precision: Precision,
    threads: usize,
) -> crate::error::Result<Vec<Box<Workspace<A, P, S>>>> {
    trainer.workspace.set_precision(precision)?;
    if threads > 1 {
        trainer.workspace.set_parallel(crate::pool::pool(threads)?);
    }
    let slices = if precision == Precision::Bf16 {
        1
    } else {
        threads
    };
    (1..slices.max(1))
        .map(|_| {
            let mut ws = boxed::<Workspace<A, P, S>>(());
            ws.set_precision(precision)?;
            Ok(ws)
        })
        .collect()
}

impl<A: Arch, const P: usize, const S: usize> QPolicy for ThreadedLearner<'_, A, P, S> {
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
}

impl<A: Arch, const P: usize, const S: usize> QLearner for ThreadedLearner<'_, A, P, S> {
    fn update(&mut self, batch: &Batch<'_>) -> Result<UpdateStats, NetError> {
        let n_actions = self.trainer.online.n_actions();
        let n = batch.validate(n_actions)?;
        let threads = self.threads().min(n.max(1));
        let per = n.div_ceil(threads.max(1));
        let (online, target, td, ws0) = self.trainer.parts();
        let td: TdConfig = *td;
        // Slice t's workspace and result, each touched by the one share that runs t.
        let slots: Vec<std::sync::Mutex<&mut Workspace<A, P, S>>> = std::iter::once(ws0)
            .chain(self.extra[..threads - 1].iter_mut().map(|w| &mut **w))
            .map(std::sync::Mutex::new)
            .collect();
        let results: Vec<std::sync::Mutex<Result<(f32, f32), NetError>>> = (0..threads)
            .map(|_| std::sync::Mutex::new(Ok((0.0, 0.0))))
            .collect();
        let job = |t: usize| {
            let range = (t * per).min(n)..((t + 1) * per).min(n);
            let mut ws = slots[t].lock().unwrap_or_else(|e| e.into_inner());
            let r = ws
                .td_gradient(online, target, batch, range.clone(), &td)
                .map(|loss| (loss, slice_q_sum(&**ws, batch, range, n_actions)));
            *results[t].lock().unwrap_or_else(|e| e.into_inner()) = r;
        };
        // Without the pool (threads could not be started) the slices run here, in
        // order: the same sums.
        match crate::pool::pool(threads) {
            Ok(pool) => dqn_core::learn::net::Parallel::run(pool, &job),
            Err(_) => (0..threads).for_each(job),
        }
        drop(slots);
        let (mut loss, mut q) = (0.0f32, 0.0f32);
        for r in results {
            let (l, qs) = r.into_inner().unwrap_or_else(|e| e.into_inner())?;
            loss += l;
            q += qs;
        }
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
