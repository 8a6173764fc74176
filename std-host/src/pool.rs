//! The persistent worker threads the core's bf16 passes and optimizer split their work
//! over ([`dqn_core::learn::net::Parallel`]), built on first use and kept for the life
//! of the process, so no update starts a thread.
//!
//! One update hands out dozens of jobs a few microseconds to a millisecond long, one per
//! matrix product, so the hand-off must cost far less than a thread wake-up: the calling
//! thread runs share 0 itself, and each worker spins on the job counter for a while
//! after its last job before it sleeps on a condition variable. Between updates (the
//! agent stepping the emulator) the workers are asleep and cost nothing.

use dqn_core::learn::net::Parallel;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How long an idle worker spins before it sleeps: longer than the gaps between the
/// products of one update, shorter than the agent's steps between updates.
const SPIN: Duration = Duration::from_micros(200);

/// A job as the workers see it: the caller's closure with its lifetime erased.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn(usize) + Sync));

// SAFETY: the closure is `Sync`, so calling it from other threads is allowed; the pointer
// is only dereferenced while `Pool::run` (which owns the borrow) waits for every worker.
unsafe impl Send for Job {}

struct Shared {
    /// The current job, replaced by each `run`.
    job: Mutex<Option<Job>>,
    wake: Condvar,
    /// Jobs handed out so far; a worker runs each new one once.
    epoch: AtomicU64,
    /// Workers still running the current job.
    running: AtomicUsize,
    /// Workers asleep on `wake`.
    sleeping: AtomicUsize,
    /// A worker's share of the current job panicked.
    panicked: AtomicBool,
}

/// A pool of `threads` threads: the caller and `threads - 1` workers.
pub struct Pool {
    shared: Arc<Shared>,
    threads: usize,
    /// `run` is not reentrant: one job at a time.
    busy: Mutex<()>,
}

impl Parallel for Pool {
    fn threads(&self) -> usize {
        self.threads
    }

    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let _one = self.busy.lock().unwrap_or_else(|e| e.into_inner());
        let s = &*self.shared;
        // SAFETY (lifetime erasure): every worker's call of this pointer ends before
        // `running` reaches zero, which this function waits for before it returns, so
        // the closure outlives every use.
        let erased: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(job) };
        s.running.store(self.threads - 1, Ordering::Relaxed);
        {
            let mut slot = s.job.lock().unwrap_or_else(|e| e.into_inner());
            *slot = Some(Job(erased));
            s.epoch.fetch_add(1, Ordering::Release);
        }
        if s.sleeping.load(Ordering::Acquire) > 0 {
            s.wake.notify_all();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| job(0)));
        while s.running.load(Ordering::Acquire) != 0 {
            std::hint::spin_loop();
        }
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::AcqRel) {
            panic!("a worker thread panicked in a network job");
        }
    }
}

fn worker(s: Arc<Shared>, t: usize) {
    let mut seen = 0u64;
    loop {
        let start = Instant::now();
        let mut spins = 0u32;
        while s.epoch.load(Ordering::Acquire) == seen {
            std::hint::spin_loop();
            spins = spins.wrapping_add(1);
            if spins % 1024 == 0 && start.elapsed() > SPIN {
                let mut slot = s.job.lock().unwrap_or_else(|e| e.into_inner());
                s.sleeping.fetch_add(1, Ordering::AcqRel);
                while s.epoch.load(Ordering::Acquire) == seen {
                    slot = s.wake.wait(slot).unwrap_or_else(|e| e.into_inner());
                }
                s.sleeping.fetch_sub(1, Ordering::AcqRel);
                break;
            }
        }
        seen = s.epoch.load(Ordering::Acquire);
        let job = *s.job.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(Job(f)) = job {
            // SAFETY: see `Pool::run`: the closure lives until `running` is zero.
            let f = unsafe { &*f };
            if catch_unwind(AssertUnwindSafe(|| f(t))).is_err() {
                s.panicked.store(true, Ordering::Release);
            }
        }
        s.running.fetch_sub(1, Ordering::AcqRel);
    }
}

/// The process's pool of `threads` threads (built on first use).
pub fn pool(threads: usize) -> Result<&'static Pool, String> {
    static POOLS: OnceLock<Mutex<Vec<&'static Pool>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(Vec::new()));
    let mut pools = pools
        .lock()
        .map_err(|_| "worker pool registry poisoned".to_string())?;
    if let Some(p) = pools.iter().find(|p| p.threads == threads) {
        return Ok(p);
    }
    if threads == 0 {
        return Err("a worker pool needs at least one thread".to_string());
    }
    let shared = Arc::new(Shared {
        job: Mutex::new(None),
        wake: Condvar::new(),
        epoch: AtomicU64::new(0),
        running: AtomicUsize::new(0),
        sleeping: AtomicUsize::new(0),
        panicked: AtomicBool::new(false),
    });
    for t in 1..threads {
        let s = Arc::clone(&shared);
        std::thread::Builder::new()
            .name(format!("dqn-worker-{t}"))
            .spawn(move || worker(s, t))
            .map_err(|e| format!("cannot start {threads} worker threads: {e}"))?;
    }
    // One pool per thread count for the whole process: leaked on purpose.
    let p: &'static Pool = Box::leak(Box::new(Pool {
        shared,
        threads,
        busy: Mutex::new(()),
    }));
    pools.push(p);
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_share_runs_once_per_job() {
        let p = pool(3).unwrap();
        for round in 0..2000 {
            let hits: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
            p.run(&|t| {
                hits[t].fetch_add(1, Ordering::Relaxed);
            });
            for h in &hits {
                assert_eq!(h.load(Ordering::Relaxed), 1, "round {round}");
            }
            if round % 500 == 0 {
                // Let the workers fall asleep, so the wake-up path runs too.
                std::thread::sleep(Duration::from_millis(2));
            }
        }
    }
}
