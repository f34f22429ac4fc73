//! What the penalties' kernels tell of their work as they run, for a cost
//! model outside the product (the lab's `bench scaling`).
//!
//! A kernel is generic over its [`Counter`]. Every hook does nothing by
//! default and the production entry points ([`super::relative_reachability`],
//! [`super::attainable_utility`], ...) use [`Uncounted`], so the kernels they
//! run have no counting and no clock in them after monomorphisation. A
//! counter that keeps counts, and the clocks that time the phases, belong
//! to whoever measures ([`super::relative_reachability_counted`],
//! [`super::attainable_utility_counted`]).

/// A phase of a kernel, which a counter may time apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Relative reachability's coverage steps.
    Coverage,
    /// Relative reachability's shortfall sums.
    Shortfalls,
    /// AUP's value-iteration sweeps.
    Improvement,
    /// AUP's policy-evaluation sweeps, the rollout values' included.
    Evaluation,
}

/// What a kernel counts. The sizes (`RowBytes` .. `Shortfalls`, `Rows` ..
/// `Actions`) are given once per run; the rest as the work is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    /// Reachability: coverage rows written (one state's coverage for one
    /// block of columns).
    RowsWritten,
    /// Reachability: transition entries read (every entry of every row a
    /// step checked).
    EntriesRead,
    /// Reachability: transition entries whose coverage row entered a sum
    /// (the f64 kernel checks an entry to a state whose coverage is still
    /// all zero, and sums only the others; the bit kernel sums every one).
    EntriesSummed,
    /// Reachability: row sums formed (the f64 kernel's each start from
    /// zeros).
    SumsFormed,
    /// Reachability: row sums taken into a state's coverage row, by a copy
    /// or a max (f64 kernel; the bit kernel's OR is its sum).
    SumsCombined,
    /// Reachability: word operations of the shortfall sums.
    ShortfallWords,
    /// Reachability's size: bytes of one coverage row (a block of columns,
    /// in f64 or bits).
    RowBytes,
    /// Reachability's size: bytes of one transition entry.
    EntryBytes,
    /// Reachability's size: blocks of columns.
    Blocks,
    /// Reachability's size: the shortfalls (target pairs of states) every
    /// block adds to.
    Shortfalls,
    /// AUP: value-iteration sweeps (every action of every swept state).
    Improvements,
    /// AUP: Jacobi sweeps with the recorded actions (one action per state
    /// and reward).
    Evaluations,
    /// AUP's size: states each sweep visits.
    Rows,
    /// AUP's size: transition entries of every action of those states.
    Entries,
    /// AUP's size: auxiliary rewards (values per state).
    Rewards,
    /// AUP's size: actions per state.
    Actions,
}

/// What a kernel did, told as it does it. Kernels that run in parallel
/// chunks give each chunk its own counter (`Default`) and [`Counter::join`]
/// them.
pub trait Counter: Default + Send {
    /// Whether this counter keeps anything: a kernel skips the work of
    /// telling it (sizing a sweep, joining its chunks under a lock) when
    /// it does not.
    const KEEPS: bool = true;

    /// The kernel enters `phase` (a counter may read its clock).
    #[inline(always)]
    fn enter(&mut self, _phase: Phase) {}

    /// The kernel leaves `phase`.
    #[inline(always)]
    fn leave(&mut self, _phase: Phase) {}

    /// `n` more of `count` (a size: its value).
    #[inline(always)]
    fn add(&mut self, _count: Count, _n: u64) {}

    /// Another chunk's counter, taken into this one. Required: a counter
    /// that kept counts and dropped a chunk's would undercount silently.
    fn join(&mut self, other: Self);
}

/// The counter of every production call: keeps nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Uncounted;

impl Counter for Uncounted {
    const KEEPS: bool = false;

    #[inline(always)]
    fn join(&mut self, _other: Self) {}
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A counter that keeps every count and the phases in the order told.
    #[derive(Default)]
    pub(crate) struct Kept {
        pub(crate) counts: Vec<(Count, u64)>,
        pub(crate) phases: Vec<(bool, Phase)>,
    }

    impl Kept {
        pub(crate) fn total(&self, what: Count) -> u64 {
            self.counts
                .iter()
                .filter(|(c, _)| *c == what)
                .map(|(_, n)| n)
                .sum()
        }
    }

    impl Counter for Kept {
        fn enter(&mut self, phase: Phase) {
            self.phases.push((true, phase));
        }
        fn leave(&mut self, phase: Phase) {
            self.phases.push((false, phase));
        }
        fn add(&mut self, count: Count, n: u64) {
            self.counts.push((count, n));
        }
        fn join(&mut self, other: Self) {
            self.counts.extend(other.counts);
            self.phases.extend(other.phases);
        }
    }
}
