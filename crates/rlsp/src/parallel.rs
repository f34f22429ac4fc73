//! Per-state kernels split into fixed blocks of states, run by rayon on
//! large MDPs and on the calling thread on small ones. Each state's result
//! depends only on its inputs, so any thread count gives bit-identical
//! results.

use rayon::prelude::*;

/// States per parallel task: large enough to amortise scheduling, small
/// enough to balance two cores on the paper's 7,840-state problems.
pub(crate) const BLOCK: usize = 1024;

/// Below this many states everything runs on the calling thread.
pub(crate) const PARALLEL_MIN: usize = 1 << 20;

/// Runs `f(s, row_a, row_b, scratch)` for every state, where `row_a` and
/// `row_b` are state `s`'s rows of `a` and `b` (`wa` and `wb` entries per
/// state), in parallel blocks for large MDPs; each block allocates its
/// scratch space once.
pub(crate) fn for_each_state(
    a: &mut [f64],
    wa: usize,
    b: &mut [f64],
    wb: usize,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64], &mut [f64]) + Sync,
) {
    let n = a.len() / wa;
    debug_assert_eq!(b.len(), n * wb);
    let block = |(k, (ca, cb)): (usize, (&mut [f64], &mut [f64]))| {
        let mut scratch = vec![0.0; scratch_len];
        for (i, (ra, rb)) in ca.chunks_mut(wa).zip(cb.chunks_mut(wb)).enumerate() {
            f(k * BLOCK + i, ra, rb, &mut scratch);
        }
    };
    if n >= PARALLEL_MIN {
        a.par_chunks_mut(BLOCK * wa)
            .zip(b.par_chunks_mut(BLOCK * wb))
            .enumerate()
            .for_each(block);
    } else {
        a.chunks_mut(BLOCK * wa)
            .zip(b.chunks_mut(BLOCK * wb))
            .enumerate()
            .for_each(block);
    }
}

/// [`for_each_state`] with a single output.
pub(crate) fn for_each_row(
    out: &mut [f64],
    width: usize,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) + Sync,
) {
    let n = out.len() / width;
    let block = |(k, chunk): (usize, &mut [f64])| {
        let mut scratch = vec![0.0; scratch_len];
        for (i, row) in chunk.chunks_mut(width).enumerate() {
            f(k * BLOCK + i, row, &mut scratch);
        }
    };
    if n >= PARALLEL_MIN {
        out.par_chunks_mut(BLOCK * width)
            .enumerate()
            .for_each(block);
    } else {
        out.chunks_mut(BLOCK * width).enumerate().for_each(block);
    }
}
