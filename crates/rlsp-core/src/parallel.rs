//! Per-state kernels split into fixed blocks of states, run by rayon on
//! large MDPs and on the calling thread on small ones. Each state's result
//! depends only on its inputs, so any thread count gives bit-identical
//! results.

use crate::bitset;
use rayon::prelude::*;

/// States per parallel task: large enough to amortise scheduling, small
/// enough to balance two cores on the paper's 7,840-state problems.
pub(crate) const BLOCK: usize = 1024;

/// Below this many states everything runs on the calling thread: under it
/// the hand-off to a second thread per loop cost more than it saved.
pub(crate) const PARALLEL_MIN: usize = 1 << 16;

/// Unit tests lower the threshold to run the parallel paths on small
/// problems (results are identical either way, so tests running at the
/// same time are unaffected).
#[cfg(test)]
pub(crate) static TEST_PARALLEL_MIN: std::sync::atomic::AtomicUsize =
    std::sync::atomic::AtomicUsize::new(PARALLEL_MIN);

/// Whether `n` rows are worth splitting across threads.
#[inline]
pub(crate) fn in_parallel(n: usize) -> bool {
    #[cfg(test)]
    return n >= TEST_PARALLEL_MIN.load(std::sync::atomic::Ordering::Relaxed);
    #[cfg(not(test))]
    return n >= PARALLEL_MIN;
}

/// The rows a kernel visits: all of them ([`AllRows`]) or those whose bit
/// is set ([`SetRows`]; the others are left as they are, and skipping a
/// 64-row word costs one comparison). A type, not a value, so that each
/// kernel is compiled with one loop and its closure inlined there.
trait RowSet: Copy + Sync {
    /// Calls `f(s)` for the visited rows among `first..first + len`
    /// (`first` a multiple of 64), in increasing order.
    fn visit(self, first: usize, len: usize, f: impl FnMut(usize));
}

#[derive(Clone, Copy)]
struct AllRows;

impl RowSet for AllRows {
    #[inline(always)]
    fn visit(self, first: usize, len: usize, f: impl FnMut(usize)) {
        (first..first + len).for_each(f);
    }
}

#[derive(Clone, Copy)]
struct SetRows<'a>(&'a [u64]);

impl RowSet for SetRows<'_> {
    #[inline(always)]
    fn visit(self, first: usize, len: usize, f: impl FnMut(usize)) {
        bitset::for_each_in(self.0, first, len, f);
    }
}

/// Runs `f(first, block_a, block_b)` for consecutive blocks of [`BLOCK`]
/// rows of `a` and `b` (`wa` and `wb` numbers per row), `first` being the
/// block's first row: in parallel for large MDPs, else on this thread.
/// Returns the blocks' results merged in block order, starting from
/// `identity` (which `merge` must leave unchanged).
pub(crate) fn fold_blocks_of_two<R: Copy + Send + Sync>(
    a: &mut [f64],
    wa: usize,
    b: &mut [f64],
    wb: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) -> R + Sync,
    (identity, merge): (R, impl Fn(R, R) -> R + Sync + Send),
) -> R {
    let n = a.len() / wa;
    debug_assert_eq!(b.len(), n * wb);
    let block = |(k, (ca, cb)): (usize, (&mut [f64], &mut [f64]))| f(k * BLOCK, ca, cb);
    if in_parallel(n) {
        a.par_chunks_mut(BLOCK * wa)
            .zip(b.par_chunks_mut(BLOCK * wb))
            .enumerate()
            .map(block)
            .reduce(|| identity, &merge)
    } else {
        a.chunks_mut(BLOCK * wa)
            .zip(b.chunks_mut(BLOCK * wb))
            .enumerate()
            .map(block)
            .fold(identity, &merge)
    }
}

/// [`fold_blocks_of_two`] with one output.
pub(crate) fn fold_blocks_of_one<R: Copy + Send + Sync>(
    out: &mut [f64],
    width: usize,
    f: impl Fn(usize, &mut [f64]) -> R + Sync,
    (identity, merge): (R, impl Fn(R, R) -> R + Sync + Send),
) -> R {
    let n = out.len() / width;
    let block = |(k, chunk): (usize, &mut [f64])| f(k * BLOCK, chunk);
    if in_parallel(n) {
        out.par_chunks_mut(BLOCK * width)
            .enumerate()
            .map(block)
            .reduce(|| identity, &merge)
    } else {
        out.chunks_mut(BLOCK * width)
            .enumerate()
            .map(block)
            .fold(identity, &merge)
    }
}

/// [`fold_blocks_of_two`] without a result.
pub(crate) fn blocks_of_two(
    a: &mut [f64],
    wa: usize,
    b: &mut [f64],
    wb: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) + Sync,
) {
    fold_blocks_of_two(a, wa, b, wb, f, ((), |(), ()| ()));
}

/// [`fold_blocks_of_one`] without a result.
pub(crate) fn blocks_of_one(out: &mut [f64], width: usize, f: impl Fn(usize, &mut [f64]) + Sync) {
    fold_blocks_of_one(out, width, f, ((), |(), ()| ()));
}

/// Numbers of scratch a block keeps on the stack: three per action for up
/// to 32 actions. Longer scratch goes on the heap.
const STACK_SCRATCH: usize = 96;

/// Runs `f` on `len` zeros of scratch, on the stack when they fit: the
/// per-block kernels run once per block and step, so a small MDP's
/// gradient would otherwise allocate (and free) once per step, each time
/// through the counting allocator's shared counters.
#[inline(always)]
pub(crate) fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    if len <= STACK_SCRATCH {
        let mut stack = [0.0; STACK_SCRATCH];
        f(&mut stack[..len])
    } else {
        f(&mut vec![0.0; len])
    }
}

/// The two-output kernel behind [`for_each_state`] and
/// [`for_each_set_state`].
fn rows_of_two(
    a: &mut [f64],
    wa: usize,
    b: &mut [f64],
    wb: usize,
    rows: impl RowSet,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64], &mut [f64]) + Sync,
) {
    blocks_of_two(a, wa, b, wb, |first, ca, cb| {
        with_scratch(scratch_len, |scratch| {
            rows.visit(first, ca.len() / wa, |s| {
                let i = s - first;
                f(
                    s,
                    &mut ca[i * wa..(i + 1) * wa],
                    &mut cb[i * wb..(i + 1) * wb],
                    scratch,
                );
            });
        });
    });
}

/// The one-output kernel behind [`for_each_row`] and [`for_each_set_row`].
fn rows_of_one(
    out: &mut [f64],
    width: usize,
    rows: impl RowSet,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) + Sync,
) {
    blocks_of_one(out, width, |first, chunk| {
        with_scratch(scratch_len, |scratch| {
            rows.visit(first, chunk.len() / width, |s| {
                let i = s - first;
                f(s, &mut chunk[i * width..(i + 1) * width], scratch);
            });
        });
    });
}

/// Visits the rows `first..first + len` (`first` a multiple of 64) whose
/// bit is set, 64 rows at a time: `prepare(ctx, s)` for each returns an
/// argument and what `finish` needs; `batch` then maps the arguments to
/// values in one call (a vectorised `exp` or `ln`), and `finish(ctx, s,
/// kept, value)` completes each row.
#[inline(always)]
pub(crate) fn batched<C: ?Sized, T: Copy + Default>(
    ctx: &mut C,
    bits: &[u64],
    first: usize,
    len: usize,
    batch: fn(&[f64], &mut [f64]),
    mut prepare: impl FnMut(&mut C, usize) -> (f64, T),
    mut finish: impl FnMut(&mut C, usize, T, f64),
) {
    let (mut args, mut values, mut kept) = ([0.0; 64], [0.0; 64], [T::default(); 64]);
    let words = &bits[first / 64..(first + len).div_ceil(64)];
    for (w, &word) in words.iter().enumerate() {
        if word == 0 {
            continue;
        }
        let mut j = 0;
        bitset::for_each_in_word(first + 64 * w, word, |s| {
            (args[j], kept[j]) = prepare(ctx, s);
            j += 1;
        });
        batch(&args[..j], &mut values[..j]);
        let mut j = 0;
        bitset::for_each_in_word(first + 64 * w, word, |s| {
            finish(ctx, s, kept[j], values[j]);
            j += 1;
        });
    }
}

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
    rows_of_two(a, wa, b, wb, AllRows, scratch_len, f);
}

/// [`for_each_state`] for the states whose bit is set in `bits`.
pub(crate) fn for_each_set_state(
    a: &mut [f64],
    wa: usize,
    b: &mut [f64],
    wb: usize,
    bits: &[u64],
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64], &mut [f64]) + Sync,
) {
    rows_of_two(a, wa, b, wb, SetRows(bits), scratch_len, f);
}

/// [`for_each_state`] with a single output.
pub(crate) fn for_each_row(
    out: &mut [f64],
    width: usize,
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) + Sync,
) {
    rows_of_one(out, width, AllRows, scratch_len, f);
}

/// [`for_each_row`] for the rows whose bit is set in `bits` (one bit per
/// row).
pub(crate) fn for_each_set_row(
    out: &mut [f64],
    width: usize,
    bits: &[u64],
    scratch_len: usize,
    f: impl Fn(usize, &mut [f64], &mut [f64]) + Sync,
) {
    rows_of_one(out, width, SetRows(bits), scratch_len, f);
}
