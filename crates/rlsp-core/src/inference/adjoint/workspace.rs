//! What one adjoint gradient works on: its inputs ([`Setup`]) and the
//! buffers kept between gradients (`Workspace`), shared by both passes.

use crate::inference::layers::Layers;
use crate::inference::outcomes::Outcomes;
use crate::inference::step::StepInput;
use crate::mdp::TabularMdp;

/// The problem one gradient is taken on.
pub(crate) struct Setup<'a> {
    /// The MDP.
    pub(crate) mdp: &'a TabularMdp,
    /// Its pairs grouped by successor row.
    pub(crate) outcomes: &'a Outcomes,
    /// r(s) = theta . f(s).
    pub(crate) reward: &'a [f64],
    /// ln p(s_{-T}).
    pub(crate) log_initial: &'a [f64],
    /// The layers for `log_initial`, `horizon` and `observed`.
    pub(crate) layers: &'a Layers,
    /// H, in actions.
    pub(crate) horizon: usize,
    /// Alice's temperature tau (positive).
    pub(crate) temperature: f64,
    /// s_0.
    pub(crate) observed: usize,
}

impl Setup<'_> {
    pub(super) fn step(&self) -> StepInput<'_> {
        StepInput {
            mdp: self.mdp,
            outcomes: self.outcomes,
            layers: self.layers,
            reward: self.reward,
            temperature: self.temperature,
        }
    }
}

/// The large buffers of one gradient, kept between calls: allocating them
/// afresh costs a page fault per 4 KiB on every call (at H_A = 99 on the
/// paper's problems that was a third of the run time).
#[derive(Default)]
pub struct Workspace {
    pub(super) values: Vec<f64>,
    pub(super) hot: Vec<f64>,
    pub(super) cold: Vec<f64>,
    pub(super) linear: Vec<f64>,
    pub(super) flows: Vec<f64>,
    pub(super) sums: Vec<f64>,
    pub(super) weights: Vec<f64>,
    pub(super) tables: Vec<f64>,
    pub(super) norms: Vec<f64>,
    pub(super) betas: Vec<f64>,
    /// Recompute every step in pass 2 even where replay would fit (tests
    /// compare the two paths).
    pub(crate) never_replay: bool,
    /// How many steps the last gradient replayed (tests check that the
    /// fast path is taken).
    pub(crate) replayed_steps: usize,
    /// q_t, nu_t and their successors.
    pub(super) vectors: [Vec<f64>; 4],
}

/// `v` resized to exactly `len` (contents unspecified).
pub(super) fn reuse(v: &mut Vec<f64>, len: usize) -> Vec<f64> {
    let mut v = std::mem::take(v);
    v.resize(len, 0.0);
    v.truncate(len);
    v
}

/// A [`Workspace`] behind a lock, one per `InferenceProblem`; a call that finds it taken (the
/// same problem evaluated on two threads at once) allocates its own.
#[derive(Default)]
pub(crate) struct WorkspaceCell(std::sync::Mutex<Workspace>);

impl WorkspaceCell {
    pub(crate) fn with<T>(&self, f: impl FnOnce(&mut Workspace) -> T) -> T {
        match self.0.try_lock() {
            Ok(mut ws) => f(&mut ws),
            Err(_) => f(&mut Workspace::default()),
        }
    }
}

impl Clone for WorkspaceCell {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for WorkspaceCell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("WorkspaceCell")
    }
}
