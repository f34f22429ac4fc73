//! The No-U-Turn sampler (Hoffman and Gelman 2014) of the `nuts-rs` crate on
//! the posterior over theta (docs/model.md section 4b), driven by
//! [`super::InferenceProblem::log_posterior_gradient`], the exact adjoint gradient.
//!
//! Each chain warms up for `tune` draws, adapting the step size (dual
//! averaging towards an acceptance statistic of 0.8) and a diagonal mass
//! matrix (from the draws' and gradients' variances), then keeps `draws`
//! draws. Chains run in parallel, one per rayon task; each owns its
//! generator, seeded from (`seed`, chain index), and its copy of the
//! problem, so the draws do not depend on the thread count.

use super::convergence::PosteriorSummary;
#[cfg(test)]
use super::MAX_SAMPLES;
use super::{Posterior, Prior};
use crate::error::{CoreError, Result};
use nuts_rs::rand::SeedableRng as _;
use nuts_rs::{Chain, CpuLogpFunc, CpuMath, DiagNutsSettings, HasDims, LogpError, Settings};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Most chains one run may have.
pub const MAX_CHAINS: usize = 256;

/// Most tree depth allowed: a tree of depth d costs up to 2^d gradients.
pub const MAX_TREE_DEPTH: u64 = 20;

/// Settings of [`Nuts`]; `Default` is 4 chains of 1000 warm-up and 1000
/// kept draws, tree depth at most 10, seed 0 (the defaults of Stan and
/// nutpie).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NutsParams {
    /// Kept draws per chain (1000).
    pub draws: usize,
    /// Warm-up draws per chain, used to adapt the step size and mass matrix
    /// and then discarded (1000).
    pub tune: usize,
    /// Number of chains (4).
    pub chains: usize,
    /// Seed of the chains' generators and starting points (0).
    pub seed: u64,
    /// Largest tree depth (10): at most 2^depth - 1 leapfrog steps a draw.
    pub max_depth: u64,
}

impl Default for NutsParams {
    fn default() -> Self {
        Self {
            draws: 1000,
            tune: 1000,
            chains: 4,
            seed: 0,
            max_depth: 10,
        }
    }
}

/// The No-U-Turn sampler over a [`Posterior`] (one observation's
/// [`super::InferenceProblem`] or a joint one).
#[derive(Clone, Debug)]
pub struct Nuts {
    params: NutsParams,
}

impl Nuts {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`CoreError::OutOfRange`] for zero draws, more than
    /// [`super::MAX_SAMPLES`] draws in all, zero chains or more than
    /// [`MAX_CHAINS`], and a tree depth outside 1..=[`MAX_TREE_DEPTH`].
    ///
    /// # Examples
    /// ```
    /// use rlsp_core::inference::{Nuts, NutsParams};
    /// assert!(Nuts::new(NutsParams::default()).is_ok());
    /// assert!(Nuts::new(NutsParams { draws: 0, ..Default::default() }).is_err());
    /// ```
    pub fn new(params: NutsParams) -> Result<Self> {
        let range = |what: &'static str, bound: String, value: f64| CoreError::OutOfRange {
            what,
            bound,
            value,
        };
        if params.draws == 0 {
            return Err(range("number of draws", "at least 1".into(), 0.0));
        }
        if params.chains == 0 || params.chains > MAX_CHAINS {
            return Err(range(
                "number of chains",
                format!("between 1 and {MAX_CHAINS}"),
                params.chains as f64,
            ));
        }
        let total = params.draws.saturating_mul(params.chains);
        if total > super::MAX_SAMPLES {
            return Err(range(
                "draws times chains",
                format!("at most {}", super::MAX_SAMPLES),
                total as f64,
            ));
        }
        if params.tune > super::MAX_SAMPLES {
            return Err(range(
                "number of warm-up draws",
                format!("at most {}", super::MAX_SAMPLES),
                params.tune as f64,
            ));
        }
        if params.max_depth == 0 || params.max_depth > MAX_TREE_DEPTH {
            return Err(range(
                "tree depth",
                format!("between 1 and {MAX_TREE_DEPTH}"),
                params.max_depth as f64,
            ));
        }
        Ok(Self { params })
    }

    /// Runs the chains in parallel on rayon's pool.
    ///
    /// # Errors
    /// [`CoreError::Unreachable`] if s_0 is unreachable at a chain's start,
    /// [`CoreError::StuckChain`] if a chain kept its first draw throughout,
    /// [`CoreError::Sampler`] for a failure inside `nuts-rs`, and any other
    /// error of [`Posterior::log_posterior_gradient`]. A theta under
    /// which s_0 is unreachable inside a trajectory counts as a divergence,
    /// not an error.
    pub fn run<P: Posterior>(&self, problem: &P) -> Result<NutsSamples> {
        self.check_memory(problem)?;
        let dim = problem.dim();
        self.run_target(dim, |chain| {
            let start = start_theta(&problem.prior_blocks(), self.params.seed, chain);
            (Own(problem.clone()), start)
        })
    }

    /// Each chain evaluates gradients on its own copy of the problem, so
    /// each running chain holds a gradient workspace: refuses what would
    /// not fit the memory budget.
    fn check_memory<P: Posterior>(&self, problem: &P) -> Result<()> {
        let in_flight = self.params.chains.min(rayon::current_num_threads()) as u128;
        crate::memory::check(
            &format!("the gradient tables of {in_flight} NUTS chains at once"),
            in_flight * problem.gradient_bytes(),
            "use fewer chains (or threads), a shorter horizon or a smaller problem",
        )
    }

    /// [`Nuts::run`] from a warm start (its warm-up as these parameters
    /// say: [`warm_tune`] of a cold one's is enough).
    ///
    /// # Errors
    /// As [`Nuts::run`]; [`CoreError::OutOfRange`] for a warm start whose
    /// lengths are not the posterior's or whose scale is not positive and
    /// finite.
    pub fn run_warm<P: Posterior>(&self, problem: &P, warm: &WarmStart) -> Result<NutsSamples> {
        let dim = problem.dim();
        let bad = |what: &'static str| CoreError::OutOfRange {
            what,
            bound: format!("{dim} finite values (the posterior's dimension)"),
            value: f64::NAN,
        };
        if warm.centre.len() != dim || !warm.centre.iter().all(|c| c.is_finite()) {
            return Err(bad("a warm start's centre"));
        }
        if warm.scale.len() != dim || !warm.scale.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(bad("a warm start's scale"));
        }
        if warm.starts.is_empty() || warm.starts.iter().any(|s| s.len() != dim) {
            return Err(bad("a warm start's starting points"));
        }
        self.check_memory(problem)?;
        let mut out = self.run_target_with(dim, warm.step_size, |chain| {
            let theta = &warm.starts[chain % warm.starts.len()];
            let z = theta
                .iter()
                .zip(warm.centre.iter().zip(&warm.scale))
                .map(|(t, (c, s))| (t - c) / s)
                .collect();
            let target = Scaled {
                inner: Own(problem.clone()),
                centre: warm.centre.clone(),
                scale: warm.scale.clone(),
                theta: vec![0.0; dim],
            };
            (target, z)
        })?;
        for (k, v) in out.values.iter_mut().enumerate() {
            let j = k % dim;
            *v = warm.centre[j] + warm.scale[j] * *v;
        }
        Ok(out)
    }

    /// Runs one chain per index on any target; `make` gives chain `c` its
    /// density and starting point.
    fn run_target<T: Target>(
        &self,
        n_features: usize,
        make: impl Fn(usize) -> (T, Vec<f64>) + Sync,
    ) -> Result<NutsSamples> {
        self.run_target_with(n_features, None, make)
    }

    /// [`Nuts::run_target`] with a first step size to try.
    fn run_target_with<T: Target>(
        &self,
        n_features: usize,
        step_size: Option<f64>,
        make: impl Fn(usize) -> (T, Vec<f64>) + Sync,
    ) -> Result<NutsSamples> {
        let p = self.params;
        // Every chain runs to its end and the first error in chain order is
        // returned, so which error is reported does not depend on timing.
        let task = crate::progress::Task::start(
            "nuts draws (warm-up included)",
            ((p.tune + p.draws) * p.chains) as u64,
        );
        let scope = crate::memory::Scope::current();
        let runs: Vec<Result<ChainRun>> = (0..p.chains)
            .into_par_iter()
            .map(|c| {
                scope.run(|| {
                    let (target, start) = make(c);
                    run_chain(&p, c, target, &start, step_size, &task)
                })
            })
            .collect();
        let runs: Vec<ChainRun> = runs.into_iter().collect::<Result<_>>()?;
        let mut values = Vec::with_capacity(p.chains * p.draws * n_features);
        let mut out = NutsSamples {
            n_features,
            n_chains: p.chains,
            n_draws: p.draws,
            values: Vec::new(),
            divergences: Vec::with_capacity(p.chains),
            tree_depths: Vec::with_capacity(p.chains * p.draws),
            step_sizes: Vec::with_capacity(p.chains),
            gradient_evaluations: 0,
            max_depth: p.max_depth,
        };
        for run in runs {
            values.extend_from_slice(&run.values);
            out.divergences.push(run.divergences);
            out.tree_depths.extend_from_slice(&run.tree_depths);
            out.step_sizes.push(run.step_size);
            out.gradient_evaluations += run.gradients;
        }
        out.values = values;
        Ok(out)
    }
}

/// Where a rerun of NUTS on a posterior close to one already sampled
/// starts (a warm start): each chain starts at one of `starts` (theta
/// values from the earlier posterior, so in its typical set already), with
/// `step_size` as the step size adaptation's first guess where given, and
/// the sampler runs in coordinates `z` with theta = `centre + scale * z`,
/// on the earlier posterior's scale (nuts-rs still adapts its own diagonal
/// mass matrix, from the first point's gradient on: the scale shapes where
/// that adaptation starts, and the short warm-up is what the start saves). Draws are
/// returned as theta: the map is linear with a constant Jacobian, so the
/// target is the same posterior, exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct WarmStart {
    /// The earlier posterior's centre, one per coordinate.
    pub centre: Vec<f64>,
    /// Its spread, one positive value per coordinate.
    pub scale: Vec<f64>,
    /// Chain `c` starts at `starts[c % starts.len()]`.
    pub starts: Vec<Vec<f64>>,
    /// The first step size tried (in `z`), if known.
    pub step_size: Option<f64>,
}

/// The warm-up a warm start needs: a fifth of a cold start's, at least 50
/// draws (never more than the cold one).
pub fn warm_tune(tune: usize) -> usize {
    (tune / 5).max(50).min(tune)
}

/// A log density in a warm start's coordinates.
struct Scaled<T> {
    inner: T,
    centre: Vec<f64>,
    scale: Vec<f64>,
    theta: Vec<f64>,
}

impl<T: Target> Target for Scaled<T> {
    fn log_density(&mut self, z: &[f64], gradient: &mut [f64]) -> Result<f64> {
        for (t, ((c, s), z)) in self
            .theta
            .iter_mut()
            .zip(self.centre.iter().zip(&self.scale).zip(z))
        {
            *t = c + s * z;
        }
        let lp = self.inner.log_density(&self.theta, gradient)?;
        for (g, s) in gradient.iter_mut().zip(&self.scale) {
            *g *= s;
        }
        Ok(lp)
    }
}

/// A log density with its gradient: the posterior, or a test's stand-in.
pub(crate) trait Target: Send {
    /// log density at `theta`, its gradient written to `gradient`.
    fn log_density(&mut self, theta: &[f64], gradient: &mut [f64]) -> Result<f64>;
}

/// The log posterior of one chain's own copy of the problem (its own
/// workspace, so chains never contend for one).
struct Own<P>(P);

impl<P: Posterior> Target for Own<P> {
    fn log_density(&mut self, theta: &[f64], gradient: &mut [f64]) -> Result<f64> {
        let lg = self.0.log_posterior_gradient(theta)?;
        gradient.copy_from_slice(&lg.gradient);
        Ok(lg.log_likelihood)
    }
}

/// What a [`Target`] error means to `nuts-rs`: an unreachable s_0 (log
/// posterior -inf) is recoverable, a divergence that ends the trajectory;
/// anything else stops the run and is kept to be returned as it is.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct DensityError(CoreError);

impl LogpError for DensityError {
    fn is_recoverable(&self) -> bool {
        matches!(self.0, CoreError::Unreachable { .. })
    }
}

/// The adapter from a [`Target`] to `nuts-rs`: counts gradient evaluations
/// and keeps the first unrecoverable error.
struct Density<T> {
    target: T,
    dim: usize,
    counters: Arc<Mutex<Counters>>,
}

/// What a chain's density saw: shared with the driver, which cannot reach
/// the density once `nuts-rs` owns it.
#[derive(Default)]
struct Counters {
    gradients: u64,
    /// The first error that is not an unreachable s_0.
    fatal: Option<CoreError>,
    /// The latest error of any kind.
    last: Option<CoreError>,
}

impl<T> HasDims for Density<T> {
    fn dim_sizes(&self) -> HashMap<String, u64> {
        HashMap::from([("unconstrained_parameter".to_string(), self.dim as u64)])
    }
}

impl<T: Target> CpuLogpFunc for Density<T> {
    type LogpError = DensityError;
    type FlowParameters = ();
    type ExpandedVector = Vec<f64>;

    fn dim(&self) -> usize {
        self.dim
    }

    fn logp(
        &mut self,
        position: &[f64],
        gradient: &mut [f64],
    ) -> std::result::Result<f64, DensityError> {
        let result = self.target.log_density(position, gradient);
        let mut state = self.counters.lock().unwrap_or_else(|e| e.into_inner());
        state.gradients += 1;
        match result {
            Ok(lp) => Ok(lp),
            Err(e) => {
                if !matches!(e, CoreError::Unreachable { .. }) && state.fatal.is_none() {
                    state.fatal = Some(e.clone());
                }
                state.last = Some(e.clone());
                Err(DensityError(e))
            }
        }
    }

    fn expand_vector<R>(
        &mut self,
        _rng: &mut R,
        array: &[f64],
    ) -> std::result::Result<Vec<f64>, nuts_rs::CpuMathError>
    where
        R: nuts_rs::rand::Rng + ?Sized,
    {
        Ok(array.to_vec())
    }
}

/// One chain's kept draws and statistics.
struct ChainRun {
    values: Vec<f64>,
    divergences: usize,
    tree_depths: Vec<u8>,
    step_size: f64,
    gradients: u64,
}

/// The 32-byte seed of chain `chain`: `seed` and the chain index side by
/// side, so every (seed, chain) pair has its own ChaCha stream.
fn chain_seed(seed: u64, chain: usize, purpose: u8) -> [u8; 32] {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..16].copy_from_slice(&(chain as u64).to_le_bytes());
    bytes[16] = purpose;
    bytes
}

/// The depth of a NUTS tree from its number of leapfrog steps: a tree of
/// depth d has at most 2^d - 1 steps (fewer when its last doubling stops
/// early), so d = ceil(log2(steps + 1)).
fn tree_depth(steps: u64) -> u8 {
    (u64::BITS - steps.leading_zeros()) as u8
}

fn sampler_error(chain: usize, e: impl std::fmt::Display) -> CoreError {
    // nuts-rs formats some errors with their backtrace: keep one line.
    let text = e.to_string();
    CoreError::Sampler {
        message: format!("chain {chain}: {}", text.lines().next().unwrap_or_default()),
    }
}

/// Warm-up then `draws` kept draws of one chain.
fn run_chain<T: Target>(
    p: &NutsParams,
    chain: usize,
    target: T,
    start: &[f64],
    step_size: Option<f64>,
    task: &crate::progress::Task,
) -> Result<ChainRun> {
    let dim = start.len();
    let state = Arc::new(Mutex::new(Counters::default()));
    let density = Density {
        target,
        dim,
        counters: state.clone(),
    };
    let mut settings = DiagNutsSettings {
        num_tune: p.tune as u64,
        num_draws: p.draws as u64,
        maxdepth: p.max_depth,
        num_chains: p.chains,
        seed: p.seed,
        ..Default::default()
    };
    if let Some(step) = step_size.filter(|s| s.is_finite() && *s > 0.0) {
        settings.adapt_options.step_size_settings.initial_step = step;
    }
    let fatal = |e| -> CoreError {
        let kept = state
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .fatal
            .clone();
        kept.unwrap_or_else(|| sampler_error(chain, e))
    };
    let mut rng = nuts_rs::rand::rngs::ChaCha8Rng::from_seed(chain_seed(p.seed, chain, 1));
    let mut sampler = settings
        .new_chain(chain as u64, CpuMath::new(density), &mut rng)
        .map_err(fatal)?;
    // A start where s_0 is unreachable cannot be recovered from: its
    // error, recoverable inside a trajectory, is the run's error here.
    sampler.set_position(start).map_err(|e| {
        let s = state.lock().unwrap_or_else(|e| e.into_inner());
        s.fatal
            .clone()
            .or_else(|| s.last.clone())
            .unwrap_or_else(|| sampler_error(chain, e))
    })?;
    let mut run = ChainRun {
        values: Vec::with_capacity(p.draws * dim),
        divergences: 0,
        tree_depths: Vec::with_capacity(p.draws),
        step_size: 0.0,
        gradients: 0,
    };
    for i in 0..p.tune + p.draws {
        let (draw, progress) = sampler.draw().map_err(fatal)?;
        task.advance(1);
        if i >= p.tune {
            run.values.extend_from_slice(&draw);
            run.divergences += usize::from(progress.diverging);
            run.tree_depths.push(tree_depth(progress.num_steps));
            run.step_size = progress.step_size;
        }
    }
    run.gradients = state.lock().unwrap_or_else(|e| e.into_inner()).gradients;
    let first = &run.values[..dim];
    if run.values.chunks(dim).all(|d| d == first) && p.draws > 1 {
        return Err(CoreError::StuckChain {
            chain,
            draws: p.draws,
        });
    }
    Ok(run)
}

/// Chain `chain`'s start: one draw from the prior of each block of
/// coordinates (overdispersed against the posterior, so that R-hat can see
/// chains that have not met); N(0, I) where a block has no prior.
fn start_theta(blocks: &[(&Prior, usize)], seed: u64, chain: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::from_seed(chain_seed(seed, chain, 0));
    let mut out = Vec::new();
    for (prior, len) in blocks {
        match prior {
            Prior::None => {
                out.extend((0..*len).map(|_| -> f64 { StandardNormal.sample(&mut rng) }))
            }
            Prior::Gaussian { mean, std } => out.extend(mean.iter().map(|m| {
                let z: f64 = StandardNormal.sample(&mut rng);
                m + std * z
            })),
            Prior::Laplace { mean, scale } => out.extend(mean.iter().map(|m| {
                let v: f64 = rng.random::<f64>() - 0.5;
                m - scale * v.signum() * (1.0 - 2.0 * v.abs()).ln()
            })),
        }
    }
    out
}

mod samples;
pub use samples::NutsSamples;

#[cfg(test)]
mod tests;
