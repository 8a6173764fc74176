//! The [`Trainer`]: online and target networks, the optimizer moments and one
//! workspace; an update is a TD-loss gradient and one optimizer step over the flat
//! buffers.

use super::optim::Optimizer;
use super::parallel;
use super::simd::Shares;
use super::td::{Batch, TdConfig};
use super::{Arch, NetError, Params, Workspace};

/// What the trainer does on each update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainConfig {
    pub td: TdConfig,
    pub optimizer: Optimizer,
}

/// Online and target networks, optimizer state and one workspace.
#[derive(Clone)]
pub struct Trainer<A: Arch, const P: usize, const S: usize> {
    pub online: Params<A, P>,
    pub target: Params<A, P>,
    /// First moment (RMSProp's `grad_avg`, Adam's `exp_avg`).
    pub m: [f32; P],
    /// Second moment (`square_avg`, `exp_avg_sq`).
    pub v: [f32; P],
    /// Optimizer steps taken.
    pub steps: u32,
    pub config: TrainConfig,
    pub workspace: Workspace<A, P, S>,
}

// `Trainer::zeroed(config)`, built where it is to live (`util::in_place`).
crate::in_place! {
    impl[A: Arch, const P: usize, const S: usize] Trainer<A, P, S>, (c: TrainConfig) {
        zeroed { m, v }
        nested { online = (()), target = (()), workspace = (()) }
        value { steps = 0, config = c }
    }
}

impl<A: Arch, const P: usize, const S: usize> Trainer<A, P, S> {
    /// All zeros, updating with `config`. Call [`Trainer::init`] (or load parameters)
    /// before use.
    pub const fn zeroed(config: TrainConfig) -> Self {
        Trainer {
            online: Params::zeroed(),
            target: Params::zeroed(),
            m: [0.0; P],
            v: [0.0; P],
            steps: 0,
            config,
            workspace: Workspace::zeroed(),
        }
    }

    /// Fresh PyTorch-style initialisation from `seed`, target = online, zero moments.
    pub fn init(&mut self, seed: u64, n_actions: usize) -> Result<(), NetError> {
        self.online.init(seed, n_actions)?;
        self.target.copy_from(&self.online);
        self.reset_optimizer();
        Ok(())
    }

    /// Zeroes the moments and the step count.
    pub fn reset_optimizer(&mut self) {
        self.m.fill(0.0);
        self.v.fill(0.0);
        self.steps = 0;
    }

    /// Copies the online network into the target network.
    pub fn sync_target(&mut self) {
        self.target.copy_from(&self.online);
    }

    /// One training update on `batch` (on the workspace's threads, if it has any):
    /// gradient, then optimizer step. Returns the loss.
    pub fn update(&mut self, batch: &Batch<'_>) -> Result<f32, NetError> {
        let n = batch.validate(self.online.n_actions())?;
        let td = self.config.td;
        let loss = self
            .workspace
            .td_gradient(&self.online, &self.target, batch, 0..n, &td)?;
        self.apply();
        Ok(loss)
    }

    /// One optimizer step with the workspace's gradient. With the workspace's threads
    /// ([`Workspace::set_parallel`]) it runs in bands of the parameters: the rules are
    /// elementwise, so the bits do not depend on the number of bands.
    pub fn apply(&mut self) {
        let par = self.workspace.parallel();
        let g = &mut self.workspace.grads;
        self.steps = self.steps.saturating_add(1);
        let (opt, steps) = (self.config.optimizer, self.steps);
        let threads = par.map_or(1, |p| p.threads()).min(Shares::<f32>::MAX);
        match par {
            Some(par) if threads > 1 => {
                let band = |t| parallel::band(P, threads, t, 1024);
                let w = Shares::new(self.online.flat_mut(), band, threads);
                let g = Shares::new(g, band, threads);
                let m = Shares::new(&mut self.m, band, threads);
                let v = Shares::new(&mut self.v, band, threads);
                par.run(&|t| {
                    if t < threads {
                        opt.step(w.take(t), g.take(t), m.take(t), v.take(t), steps);
                    }
                });
            }
            _ => opt.step(self.online.flat_mut(), g, &mut self.m, &mut self.v, steps),
        }
    }
}
