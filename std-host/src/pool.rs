//! The persistent worker threads the core's bf16 passes and optimizer split their work
//! over ([`dqn_core::learn::net::Parallel`]): a rayon pool per thread count, built on
//! first use and kept for the life of the process, so no update starts a thread.

use dqn_core::learn::net::Parallel;
use std::sync::{Mutex, OnceLock};

/// A pool of `threads` workers.
pub struct Pool(rayon::ThreadPool);

impl Parallel for Pool {
    fn threads(&self) -> usize {
        self.0.current_num_threads()
    }

    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        self.0.broadcast(|ctx| job(ctx.index()));
    }
}

/// The process's pool of `threads` workers (built on first use).
pub fn pool(threads: usize) -> Result<&'static Pool, String> {
    static POOLS: OnceLock<Mutex<Vec<&'static Pool>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(Vec::new()));
    let mut pools = pools
        .lock()
        .map_err(|_| "worker pool registry poisoned".to_string())?;
    if let Some(p) = pools.iter().find(|p| p.threads() == threads) {
        return Ok(p);
    }
    let inner = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("dqn-worker-{i}"))
        .build()
        .map_err(|e| format!("cannot start {threads} worker threads: {e}"))?;
    // One pool per thread count for the whole process: leaked on purpose.
    let p: &'static Pool = Box::leak(Box::new(Pool(inner)));
    pools.push(p);
    Ok(p)
}
