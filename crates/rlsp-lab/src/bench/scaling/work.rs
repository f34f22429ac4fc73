//! The cost model's counters: what relative reachability's kernels and
//! AUP's sweeps computed, told through the core's
//! [`rlsp::penalties::count::Counter`] hooks, and the clocks that time
//! their phases apart. The product's kernels run with the core's
//! `Uncounted` and carry none of this.

use rlsp::penalties::count::{Count, Counter, Phase};
use std::time::Instant;

/// When the current phase began (`None` outside a phase).
#[derive(Clone, Copy, Debug, Default)]
struct Clock(Option<Instant>);

impl Clock {
    fn start(&mut self) {
        self.0 = Some(Instant::now());
    }

    /// Seconds since [`Clock::start`], and stopped.
    fn stop(&mut self) -> f64 {
        self.0.take().map_or(0.0, |t| t.elapsed().as_secs_f64())
    }
}

/// What a relative-reachability kernel computed: the coverage rows (one
/// state's coverage for one block of columns) it wrote, the transition
/// entries it read to form them (not counting the scans of predecessors
/// that choose the states to visit), and the shortfalls each block added
/// to.
#[derive(Clone, Copy, Debug, Default)]
pub struct CoverageWork {
    /// Coverage rows written.
    pub rows_written: u64,
    /// Transition entries read (every entry of every row a step checked).
    pub entries_read: u64,
    /// Transition entries whose coverage row entered a sum: the live ones
    /// of the f64 kernel (an entry to a state whose coverage is still all
    /// zero is checked, not summed), every entry of the bit kernel.
    pub entries_summed: u64,
    /// Row sums formed (f64 kernel: each starts from zeros).
    pub sums_formed: u64,
    /// Row sums taken into a state's coverage row, by a copy or a max
    /// (f64 kernel; the bit kernel's OR is its sum).
    pub sums_combined: u64,
    /// Word operations of the shortfall sums, block by block: the bit
    /// kernel's a difference and count per word of every shortfall; the
    /// f64 kernel's a difference and sum per word only where both states
    /// are live (a dead state's coverage is zero: one sum per support
    /// state stands for all of them, and one add each).
    pub shortfall_words: u64,
    /// Bytes of one coverage row: a block of columns, in f64 (stochastic)
    /// or bits (deterministic).
    pub row_bytes: u64,
    /// Bytes of one transition entry: a state index and a probability
    /// (stochastic) or a state index (deterministic).
    pub entry_bytes: u64,
    /// Blocks of columns.
    pub blocks: u64,
    /// Shortfalls (target pairs of states) every block adds to.
    pub shortfalls: u64,
    /// Seconds the coverage steps took, summed over the threads.
    pub coverage_seconds: f64,
    /// Seconds the shortfall sums took, summed over the threads.
    pub shortfall_seconds: f64,
    /// When the phase the kernel is in began.
    clock: Clock,
}

impl CoverageWork {
    /// The bytes moved if every table were read or written once per step:
    /// each coverage row written once and read once by the next step (or
    /// the shortfalls), each transition entry read once, and each block's
    /// shortfalls (f64) read and written once.
    pub fn bytes(&self) -> f64 {
        (2 * self.rows_written * self.row_bytes
            + self.entries_read * self.entry_bytes
            + 16 * self.blocks * self.shortfalls) as f64
    }

    /// The coverage steps' word operations: a multiply-add (or, for bits,
    /// an OR) per word of a row for each transition entry summed, a fill
    /// per word of each row sum formed, a copy or max per word of each sum
    /// combined, a write per word of each row written.
    pub fn coverage_operations(&self) -> f64 {
        let rows = self.entries_summed + self.sums_formed + self.sums_combined + self.rows_written;
        (rows * self.words()) as f64
    }

    /// The shortfall sums' word operations ([`CoverageWork::shortfall_words`]:
    /// a word is a column in f64, or 64 columns of bits and a count).
    pub fn shortfall_operations(&self) -> f64 {
        self.shortfall_words as f64
    }

    fn words(&self) -> u64 {
        (self.row_bytes / 8).max(1)
    }
}

impl Counter for CoverageWork {
    fn enter(&mut self, _phase: Phase) {
        self.clock.start();
    }

    fn leave(&mut self, phase: Phase) {
        let seconds = self.clock.stop();
        match phase {
            Phase::Shortfalls => self.shortfall_seconds += seconds,
            _ => self.coverage_seconds += seconds,
        }
    }

    fn add(&mut self, count: Count, n: u64) {
        match count {
            Count::RowsWritten => self.rows_written += n,
            Count::EntriesRead => self.entries_read += n,
            Count::EntriesSummed => self.entries_summed += n,
            Count::SumsFormed => self.sums_formed += n,
            Count::SumsCombined => self.sums_combined += n,
            Count::ShortfallWords => self.shortfall_words += n,
            Count::RowBytes => self.row_bytes = n,
            Count::EntryBytes => self.entry_bytes = n,
            Count::Blocks => self.blocks = n,
            Count::Shortfalls => self.shortfalls = n,
            _ => {}
        }
    }

    fn join(&mut self, other: Self) {
        self.rows_written += other.rows_written;
        self.entries_read += other.entries_read;
        self.entries_summed += other.entries_summed;
        self.sums_formed += other.sums_formed;
        self.sums_combined += other.sums_combined;
        self.shortfall_words += other.shortfall_words;
        self.coverage_seconds += other.coverage_seconds;
        self.shortfall_seconds += other.shortfall_seconds;
    }
}

/// The sweeps an attainable-utility penalty ran
/// ([`rlsp::penalties::attainable_utility_counted`]): their number is set by the
/// discount and the tolerance as the values converge, not by the problem's
/// size, so a cost model counts them (and times the two kinds apart).
#[derive(Clone, Copy, Debug, Default)]
pub struct SweepWork {
    /// Value-iteration sweeps (every action of every swept state).
    pub improvements: usize,
    /// Jacobi sweeps with the recorded actions, the rollout values'
    /// included (one action per state and reward).
    pub evaluations: usize,
    /// States each sweep visits.
    pub rows: usize,
    /// Transition entries of every action of those states.
    pub entries: usize,
    /// Auxiliary rewards (values per state).
    pub rewards: usize,
    /// Actions per state.
    pub actions: usize,
    /// Seconds the improvements took, in all.
    pub improvement_seconds: f64,
    /// Seconds the evaluations took, in all.
    pub evaluation_seconds: f64,
    /// When the phase the sweeps are in began.
    clock: Clock,
}

impl SweepWork {
    /// Bytes moved, each table read or written once per sweep at least:
    /// an improvement reads every action's transition entries (12 bytes:
    /// a `u32` state and an `f64` probability) and the values `[rows, m]`,
    /// and writes the next values and the actions; an evaluation reads one
    /// action's entries per state (at least), the values and the actions,
    /// and writes the next values.
    pub fn bytes(&self) -> f64 {
        let table = (self.rows * self.rewards) as f64;
        let improvement = 12.0 * self.entries as f64 + 8.0 * table + 12.0 * table;
        let one_action = 12.0 * self.entries as f64 / self.actions.max(1) as f64;
        let evaluation = one_action + 8.0 * table + 4.0 * table + 8.0 * table;
        self.improvements as f64 * improvement + self.evaluations as f64 * evaluation
    }
}

impl Counter for SweepWork {
    fn enter(&mut self, _phase: Phase) {
        self.clock.start();
    }

    fn leave(&mut self, phase: Phase) {
        let seconds = self.clock.stop();
        match phase {
            Phase::Improvement => self.improvement_seconds += seconds,
            _ => self.evaluation_seconds += seconds,
        }
    }

    fn add(&mut self, count: Count, n: u64) {
        let n = n as usize;
        match count {
            Count::Improvements => self.improvements += n,
            Count::Evaluations => self.evaluations += n,
            Count::Rows => self.rows = n,
            Count::Entries => self.entries = n,
            Count::Rewards => self.rewards = n,
            Count::Actions => self.actions = n,
            _ => {}
        }
    }

    fn join(&mut self, other: Self) {
        self.improvements += other.improvements;
        self.evaluations += other.evaluations;
        self.improvement_seconds += other.improvement_seconds;
        self.evaluation_seconds += other.evaluation_seconds;
    }
}
