//! The learner's threads: the trainer's workspace gets the process's worker pool
//! ([`crate::pool`]), and every layer of an update splits its products over it, as does
//! the optimizer step. Each output element is computed by one thread exactly as on one
//! thread, so a run gives the same bits whatever `--threads` is, in f32 and in bf16.

use dqn_core::learn::net::{Arch, Precision, Trainer};

use crate::error::Result;

/// Sets `trainer` up to update in `precision` on `threads` threads (the pool's, built
/// on first use).
pub fn set_up_threads<A: Arch, const P: usize, const S: usize>(
    trainer: &mut Trainer<A, P, S>,
    precision: Precision,
    threads: usize,
) -> Result<()> {
    trainer.workspace.set_precision(precision)?;
    if threads > 1 {
        trainer.workspace.set_parallel(crate::pool::pool(threads)?);
    }
    Ok(())
}
