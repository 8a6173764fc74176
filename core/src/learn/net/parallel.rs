//! Work split across the host's threads, inside a layer.
//!
//! The core starts no threads: the host hands in a [`Parallel`], a pool of persistent
//! workers that runs one job on each of its threads and returns when all are done. The
//! mixed-precision products split their output rows into one contiguous band per thread
//! (multiples of 32 rows, so the AMX kernel keeps its 2 x 2 tile blocks); the f32 passes
//! split each layer by samples, output rows or input channels over up to
//! [`LANES`](super::arch::LANES) lanes ([`super::workspace`]); and the optimizer splits
//! the parameters the same way. Every output element is computed by
//! exactly one thread with the same kernel and the same summation order as on one
//! thread, so a run gives the same bits whatever the thread count.

use core::ops::Range;

use super::simd::Shares;

/// A pool of threads the core may run jobs on.
pub trait Parallel: Sync {
    /// Threads a job runs on, the calling one included.
    fn threads(&self) -> usize;
    /// Runs `job(t)` once for every `t < threads()`, on any of the threads (in parallel
    /// where they are free), and returns when every call has returned. A share's result
    /// must not depend on which thread runs it.
    fn run(&self, job: &(dyn Fn(usize) + Sync));
}

/// Band `t` of `parts` of `0..len`, in multiples of `quantum` (the last band takes the
/// rest; a band may be empty).
pub fn band(len: usize, parts: usize, t: usize, quantum: usize) -> Range<usize> {
    let units = len.div_ceil(quantum);
    let per = units.div_ceil(parts.max(1));
    let start = (t * per * quantum).min(len);
    let end = ((t + 1) * per * quantum).min(len);
    start..end
}

/// Runs `f(t, chunk_t)` for every band `t` of `data` (bands of `quantum` elements, one
/// per thread of `par`, or all of `data` on the caller when `par` is `None`).
pub fn for_bands<T: Send>(
    par: Option<&dyn Parallel>,
    data: &mut [T],
    quantum: usize,
    f: &(dyn Fn(Range<usize>, &mut [T]) + Sync),
) {
    let threads = par.map_or(1, |p| p.threads()).clamp(1, Shares::<T>::MAX);
    match par {
        Some(p) if threads > 1 => {
            let len = data.len();
            let shares = Shares::new(data, |t| band(len, threads, t, quantum), threads);
            p.run(&|t| {
                if t < threads {
                    let r = band(len, threads, t, quantum);
                    f(r, shares.take(t));
                }
            });
        }
        _ => {
            let len = data.len();
            f(0..len, data)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_range_once() {
        for len in [0, 1, 31, 32, 33, 100, 4096] {
            for parts in 1..=4 {
                let mut next = 0;
                for t in 0..parts {
                    let r = band(len, parts, t, 32);
                    assert_eq!(r.start, next.min(len));
                    assert!(r.start.is_multiple_of(32) || r.is_empty());
                    next = r.end;
                }
                assert_eq!(next, len);
            }
        }
    }
}
