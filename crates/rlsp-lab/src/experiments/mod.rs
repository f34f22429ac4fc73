//! The paper's experiments (docs/model.md section 9) as plain data: each
//! experiment is a list of independent [`Cell`]s, and [`run_cell`] turns one
//! cell into [`Record`]s (one per robot temperature). Writing CSV, plotting
//! and reporting belong to [`crate::reproduce`]; [`claims`] checks the paper's
//! statements against the records.
//!
//! | docs/model.md section 9 | experiment | cells |
//! |---|---|---|
//! | 1 Table 1 | [`Experiment::Table1`] | 6 problems x 4 methods |
//! | 1 Figure 2 | [`Experiment::Figure2`] | 6 problems x {spec, RLSP}, with trajectories |
//! | 2 Section 5.3 | [`Experiment::UniformPrior`] | 6 problems x {known, uniform} s_{-T} |
//! | 3 Section 5.4 | [`Experiment::Horizon`] | 4 problems x 9 horizons |
//! | 4 Appendix C | [`Experiment::Sampling`] | 6 problems x 5 seeds |
//! | 5 Appendix D | [`Experiment::Combination`] | 3 problems x 2 combinations x 10 stds, 6 temperatures |
//! | 10 (beyond the paper) | [`Experiment::HorizonChoice`] | 6 problems x {known, uniform} x {true, chosen H_A} |

pub mod claims;
mod definitions;
pub mod frame_task;
pub mod questions;

pub use definitions::{
    cells, table1_cells, COMBINATION_PROBLEMS, COMBINATION_STDS, HORIZON_PROBLEMS, HORIZON_VALUES,
    SAMPLING_SEEDS, SOFT_TEMPERATURES,
};

use rlsp::evaluation::{
    choose_horizon, evaluate_temperatures, horizon_search_limit, EvaluationParams, Inference,
    InferenceOutcome, Method, RlspParams,
};
use rlsp::inference::{Init, Initial, Termination};
use rlsp::planning::rollout_seeded;
use rlsp::problems::Problem;
use rlsp::Result;

/// One experiment of docs/model.md section 9.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Experiment {
    /// Table 1: every problem x every method, hard evaluation.
    Table1,
    /// Figure 2: s_{-T}, s_0 and the robot's trajectories under pi_spec and pi_RLSP.
    Figure2,
    /// Section 5.3: known s_{-T} versus a uniform prior over s_{-T}.
    UniformPrior,
    /// Section 5.4: robustness to Alice's assumed horizon.
    Horizon,
    /// Appendix C: the MCMC sampler's posterior mean, seeds 0-4.
    Sampling,
    /// Appendix D: Additive versus Bayesian combination over prior widths.
    Combination,
    /// Beyond the paper: Alice's horizon chosen from s_0 by the Laplace
    /// evidence, against the true H_A.
    HorizonChoice,
}

impl Experiment {
    /// Every experiment, in the order `all` runs them.
    pub const ALL: [Experiment; 7] = [
        Experiment::Table1,
        Experiment::Figure2,
        Experiment::UniformPrior,
        Experiment::Horizon,
        Experiment::Sampling,
        Experiment::Combination,
        Experiment::HorizonChoice,
    ];

    /// The command-line name ("table1", "uniform-prior", ..).
    pub fn name(self) -> &'static str {
        match self {
            Experiment::Table1 => "table1",
            Experiment::Figure2 => "figure2",
            Experiment::UniformPrior => "uniform-prior",
            Experiment::Horizon => "horizon",
            Experiment::Sampling => "sampling",
            Experiment::Combination => "combination",
            Experiment::HorizonChoice => "horizon-choice",
        }
    }

    /// The paper's section the experiment reproduces.
    pub fn section(self) -> &'static str {
        match self {
            Experiment::Table1 => "Table 1 (Section 5.2)",
            Experiment::Figure2 => "Figure 2 (Section 5.2)",
            Experiment::UniformPrior => "Section 5.3",
            Experiment::Horizon => "Section 5.4 (Figure 3)",
            Experiment::Sampling => "Appendix C",
            Experiment::Combination => "Appendix D (Figure 4)",
            Experiment::HorizonChoice => "Section 6's open problem of choosing H_A",
        }
    }

    /// An experiment by its command-line name, `None` if there is none.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// How much work each cell does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    /// The published settings (docs/model.md section 9).
    #[default]
    Published,
    /// Every cell of the published grid, but one gradient step (and a short
    /// chain): for tests of the plumbing only, never for results.
    Smoke,
}

/// One independent run of an experiment: a problem, a method with all its
/// settings, and how the robot is evaluated.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The experiment the cell belongs to.
    pub experiment: Experiment,
    /// Problem name (see [`rlsp::PROBLEM_NAMES`]).
    pub problem: &'static str,
    /// The method choosing the robot's reward, with its settings.
    pub method: Method,
    /// The robot's horizon (states) and living reward; its temperature is
    /// replaced by each of `temperatures`.
    pub evaluation: EvaluationParams,
    /// Robot planning temperatures to score at (0 = hard); one record each.
    pub temperatures: Vec<f64>,
    /// Whether to record the robot's trajectory (Figure 2).
    pub trajectory: bool,
    /// Whether Alice's horizon is chosen from s_0 first
    /// ([`rlsp::evaluation::choose_horizon`] over
    /// 1..=[`rlsp::evaluation::horizon_search_limit`]), replacing the
    /// method's; the records then name the method `rlsp-auto-horizon`.
    pub choose_horizon: bool,
}

impl Cell {
    /// Alice's horizon H_A this cell assumes.
    pub fn alice_horizon(&self, problem: &Problem) -> usize {
        match &self.method {
            Method::Rlsp(p) => p.horizon.unwrap_or(problem.horizon),
            _ => problem.horizon,
        }
    }

    /// A rough cost (states x horizon x steps) used to start the longest
    /// cells first.
    pub fn cost(&self, problem: &Problem) -> f64 {
        let states = problem.mdp().n_states() as f64;
        let robot = states * self.evaluation.horizon_states as f64 * self.temperatures.len() as f64;
        match &self.method {
            Method::Rlsp(p) => {
                let h = self.alice_horizon(problem).max(1) as f64;
                let passes = match p.inference {
                    // A gradient is about four likelihood passes.
                    Inference::GradientAscent(a) => 4.0 * a.max_steps as f64,
                    Inference::Sampling(m) => m.samples as f64,
                    // A NUTS draw costs its tree: about 2^3 gradients here.
                    Inference::Nuts(n) => 32.0 * ((n.tune + n.draws) * n.chains) as f64,
                    // The ascent, then two gradients per feature.
                    Inference::Laplace(a) => 4.0 * a.max_steps as f64,
                };
                states * h * passes + robot
            }
            // Reachability computes a coverage table over the robot's horizon.
            Method::Reachability { .. } => 50.0 * robot,
            _ => robot,
        }
    }
}

/// A name from a small fixed set (an experiment, a problem, a method).
/// (An alias, so that serde reads it through [`Record`]'s own reader
/// instead of borrowing it from the input.)
pub type Name = &'static str;

/// One row of an experiment's results: every setting of the run and every
/// number it produced. Serialisable (a front end may keep each finished
/// cell's records, to resume a run cut short); reading one back interns
/// its names.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    /// Experiment name.
    #[serde(deserialize_with = "static_str")]
    pub experiment: Name,
    /// Problem name.
    #[serde(deserialize_with = "static_str")]
    pub problem: Name,
    /// Method name ("spec", "deviation", "reachability", "aup", "rlsp",
    /// "sampling", "rlsp-auto-horizon").
    #[serde(deserialize_with = "static_str")]
    pub method: Name,
    /// Alice's start for inference: "known" or "uniform" ("" for baselines).
    #[serde(deserialize_with = "static_str")]
    pub start: Name,
    /// Alice's horizon H_A in actions.
    pub horizon: usize,
    /// Learning rate of gradient ascent (RLSP only).
    pub learning_rate: Option<f64>,
    /// Most gradient steps, or the chain's length for sampling.
    pub steps: Option<usize>,
    /// Prior standard deviation (RLSP only).
    pub prior_std: Option<f64>,
    /// "additive" or "bayesian" (RLSP only).
    #[serde(default, deserialize_with = "static_str_opt")]
    pub combination: Option<Name>,
    /// Seed of the random start or of the chain.
    pub seed: Option<u64>,
    /// Penalty weight (deviation, reachability) or lambda (additive RLSP).
    pub weight: Option<f64>,
    /// The robot's horizon in states.
    pub robot_horizon: usize,
    /// Living reward per state.
    pub living_reward: f64,
    /// The robot's planning temperature (0 = hard value iteration).
    pub robot_temperature: f64,
    /// Gradient steps taken (gradient RLSP only).
    pub steps_taken: Option<usize>,
    /// Whether the early stop fired (RLSP only).
    pub converged: Option<bool>,
    /// log p(s_0 | theta_Alice) at the result (RLSP only).
    pub log_likelihood: Option<f64>,
    /// The chain's acceptance rate (sampling only).
    pub acceptance_rate: Option<f64>,
    /// The smallest bulk effective sample size over the features (sampling
    /// and NUTS only; the random walk's single chain counts as one).
    pub ess_bulk_min: Option<f64>,
    /// The largest rank-normalised split R-hat over the features (sampling
    /// and NUTS only).
    pub rhat_max: Option<f64>,
    /// Wall-clock seconds of the cell (sampling and NUTS only, for ESS per
    /// second; not written to the CSV, which stays the same on every run).
    pub seconds: Option<f64>,
    /// The inferred theta_Alice (empty for baselines).
    pub theta_alice: Vec<f64>,
    /// The theta the robot plans with (theta_spec for baselines).
    pub theta_final: Vec<f64>,
    /// Expected true return of the robot's policy plus living reward.
    pub achieved: f64,
    /// The same for the policy planned with theta_true.
    pub best: f64,
    /// achieved / best.
    pub score: f64,
    /// The robot's trajectory (state indices, s_0 first), if the cell asked.
    pub trajectory: Vec<usize>,
}

/// A name read back into a `&'static str`: the names a record holds come
/// from small fixed sets (experiments, problems, methods, starts), so each
/// distinct one is leaked once and reused.
fn intern(name: String) -> &'static str {
    use std::sync::Mutex;
    static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&n) = names.iter().find(|&&n| n == name) {
        return n;
    }
    let n: &'static str = Box::leak(name.into_boxed_str());
    names.push(n);
    n
}

fn static_str<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<&'static str, D::Error> {
    <String as serde::Deserialize>::deserialize(d).map(intern)
}

fn static_str_opt<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<&'static str>, D::Error> {
    <Option<String> as serde::Deserialize>::deserialize(d).map(|o| o.map(intern))
}

/// Runs one cell: computes the method's reward once (RLSP infers once) and
/// scores it at each of the cell's temperatures, in order.
///
/// Deterministic: every random choice is seeded by the cell.
///
/// # Errors
/// Any error of [`evaluate_temperatures`] (inference, planning).
///
/// # Panics
/// If `problem` is not the cell's problem.
pub fn run_cell(cell: &Cell, problem: &Problem) -> Result<Vec<Record>> {
    assert_eq!(problem.name, cell.problem, "run_cell: wrong problem");
    let chosen = with_chosen_horizon(cell, problem)?;
    let cell = chosen.as_ref().unwrap_or(cell);
    let started = std::time::Instant::now();
    let evaluations =
        evaluate_temperatures(problem, &cell.method, &cell.evaluation, &cell.temperatures)?;
    let seconds = started.elapsed().as_secs_f64();
    let Some(first) = evaluations.first() else {
        return Ok(Vec::new());
    };
    let reward = &first.reward;
    let horizon = cell.alice_horizon(problem);
    let mut base = Record {
        experiment: cell.experiment.name(),
        problem: cell.problem,
        method: cell.method.name(),
        start: "",
        horizon,
        learning_rate: None,
        steps: None,
        prior_std: None,
        combination: None,
        seed: None,
        weight: None,
        robot_horizon: cell.evaluation.horizon_states,
        living_reward: cell.evaluation.living_reward,
        robot_temperature: 0.0,
        steps_taken: None,
        converged: None,
        log_likelihood: None,
        acceptance_rate: None,
        ess_bulk_min: None,
        rhat_max: None,
        seconds: None,
        theta_alice: Vec::new(),
        theta_final: reward.theta.clone(),
        achieved: 0.0,
        best: 0.0,
        score: 0.0,
        trajectory: Vec::new(),
    };
    match &cell.method {
        Method::Deviation { weight } | Method::Reachability { weight, .. } => {
            base.weight = Some(*weight)
        }
        Method::Aup(a) => base.weight = Some(a.weight),
        _ => {}
    }
    if let Method::Rlsp(p) = &cell.method {
        record_rlsp_settings(&mut base, p);
        if cell.choose_horizon {
            base.method = "rlsp-auto-horizon";
        }
        if let Some(outcome) = &reward.inference {
            record_inference(&mut base, outcome);
            if base.ess_bulk_min.is_some() {
                base.seconds = Some(seconds);
            }
        }
    }
    let mut records = Vec::with_capacity(cell.temperatures.len());
    for (&temperature, e) in cell.temperatures.iter().zip(&evaluations) {
        let mut record = base.clone();
        record.robot_temperature = temperature;
        record.achieved = e.achieved;
        record.best = e.best;
        record.score = e.score;
        if cell.trajectory {
            // Hard policies are deterministic; the seed only draws the
            // apples' regrowth.
            record.trajectory =
                rollout_seeded(problem.mdp(), &e.policy, problem.observed_state, 0)?.states;
        }
        records.push(record);
    }
    Ok(records)
}

/// The cell with Alice's horizon chosen from s_0 where it asks for that
/// ([`Cell::choose_horizon`]), else `None`.
fn with_chosen_horizon(cell: &Cell, problem: &Problem) -> Result<Option<Cell>> {
    let (Method::Rlsp(p), true) = (&cell.method, cell.choose_horizon) else {
        return Ok(None);
    };
    let choice = choose_horizon(problem, p, horizon_search_limit(problem.horizon))?;
    Ok(Some(Cell {
        method: Method::Rlsp(RlspParams {
            horizon: Some(choice.horizon),
            ..p.clone()
        }),
        ..cell.clone()
    }))
}

/// RLSP's settings into a record: start, prior, combination, inference.
fn record_rlsp_settings(base: &mut Record, p: &RlspParams) {
    base.start = match p.initial {
        None | Some(Initial::Known(_)) => "known",
        Some(Initial::Uniform) => "uniform",
        Some(Initial::Distribution(_)) => "distribution",
    };
    base.prior_std = Some(p.prior_std);
    let (name, weight) = p.combination.name_and_weight();
    base.combination = Some(name);
    base.weight = weight;
    match p.inference {
        Inference::GradientAscent(a) => {
            base.learning_rate = Some(a.learning_rate);
            base.steps = Some(a.max_steps);
            base.seed = match a.init {
                Init::Random { seed } => Some(seed),
                Init::Zero => None,
            };
        }
        Inference::Sampling(m) => {
            base.method = "sampling";
            base.steps = Some(m.samples);
            base.seed = Some(m.seed);
        }
        Inference::Nuts(n) => {
            base.method = "nuts";
            base.steps = Some(n.draws);
            base.seed = Some(n.seed);
        }
        Inference::Laplace(a) => {
            base.method = "laplace";
            base.learning_rate = Some(a.learning_rate);
            base.steps = Some(a.max_steps);
            base.seed = match a.init {
                Init::Random { seed } => Some(seed),
                Init::Zero => None,
            };
        }
    }
}

/// What RLSP's inference found into a record: theta_Alice and the ascent's
/// or the chain's diagnostics.
fn record_inference(base: &mut Record, outcome: &InferenceOutcome) {
    base.theta_alice = outcome.theta().to_vec();
    if let Some(run) = outcome.ascent() {
        base.steps_taken = Some(run.trace.len());
        base.converged = Some(run.termination == Termination::Converged);
        base.log_likelihood = Some(run.log_likelihood);
    }
    let worst = |s: &rlsp::inference::PosteriorSummary| {
        (
            s.ess_bulk.iter().copied().fold(f64::INFINITY, f64::min),
            s.rhat.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    if let Some(samples) = outcome.samples() {
        base.acceptance_rate = Some(samples.acceptance_rate());
        let s = rlsp::inference::PosteriorSummary::from_draws(
            &samples.values,
            1,
            samples.n_samples(),
            samples.n_features,
        );
        let (ess, rhat) = worst(&s);
        (base.ess_bulk_min, base.rhat_max) = (Some(ess), Some(rhat));
    }
    if let Some(chains) = outcome.nuts() {
        let (ess, rhat) = worst(&chains.summary());
        (base.ess_bulk_min, base.rhat_max) = (Some(ess), Some(rhat));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rlsp::evaluation::evaluate;

    #[test]
    fn a_cell_scores_as_evaluate_does() {
        // A cell infers once and scores at each temperature; each score must
        // equal evaluate()'s at that temperature.
        for name in ["room/default", "batteries/hard"] {
            let p = Problem::by_name(name).unwrap();
            for method in Method::table1() {
                for t in [0.0, 0.5] {
                    let eval = EvaluationParams {
                        temperature: t,
                        ..Default::default()
                    };
                    let cell = Cell {
                        experiment: Experiment::Table1,
                        problem: rlsp::PROBLEM_NAMES.iter().find(|n| **n == name).unwrap(),
                        method: method.clone(),
                        evaluation: eval,
                        temperatures: vec![t],
                        trajectory: false,
                        choose_horizon: false,
                    };
                    let r = &run_cell(&cell, &p).unwrap()[0];
                    let e = evaluate(&p, &method, &eval).unwrap();
                    assert_eq!(r.score, e.score, "{name} {} t={t}", method.name());
                }
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for e in Experiment::ALL {
            assert_eq!(Experiment::by_name(e.name()).unwrap(), e);
        }
        assert!(Experiment::by_name("nope").is_none());
    }
}
