//! The cells of each experiment, with the settings of docs/model.md section 9.

use super::{Cell, Experiment, Scale};
use rlsp::evaluation::{Combination, EvaluationParams, Inference, Method, RlspParams};
use rlsp::inference::{GradientAscentParams, Init, Initial, MetropolisHastingsParams, NutsParams};

pub use rlsp::evaluation::SOFT_TEMPERATURES;
use rlsp::problems::PROBLEM_NAMES;

/// Alice's horizons H_A of Section 5.4 (the scripts' T = H_A + 1 states in
/// {1, 2, 3, 5, 10, 20, 30, 50, 100}).
pub const HORIZON_VALUES: [usize; 9] = [0, 1, 2, 4, 9, 19, 29, 49, 99];

/// The problems of the Section 5.4 figure.
pub const HORIZON_PROBLEMS: [&str; 4] = [
    "room/default",
    "train/default",
    "apples/default",
    "batteries/hard",
];

/// Prior standard deviations of Appendix D.
pub const COMBINATION_STDS: [f64; 10] = [0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0];

/// The problems of Appendix D with Alice's horizon H_A there (room 9, not
/// Table 1's 6).
pub const COMBINATION_PROBLEMS: [(&str, usize); 3] = [
    ("room/default", 9),
    ("train/default", 7),
    ("batteries/hard", 10),
];

/// Seeds of the Appendix C chains.
pub const SAMPLING_SEEDS: [u64; 5] = [0, 1, 2, 3, 4];

/// Gradient ascent of the Section 5.4 and Appendix D figures: lr 0.001,
/// 1000 steps, random start from seed 0.
fn slow_ascent() -> Inference {
    Inference::GradientAscent(GradientAscentParams {
        learning_rate: 0.001,
        max_steps: 1000,
        init: Init::Random { seed: 0 },
        ..GradientAscentParams::default()
    })
}

fn scaled(mut method: Method, scale: Scale) -> Method {
    if let (Scale::Smoke, Method::Rlsp(p)) = (scale, &mut method) {
        match &mut p.inference {
            Inference::GradientAscent(a) => a.max_steps = 1,
            Inference::Sampling(m) => {
                m.samples = 10;
                m.burn_in = 2;
            }
            Inference::Nuts(n) => {
                n.draws = 10;
                n.tune = 10;
            }
            Inference::Laplace(a) => a.max_steps = 1,
        }
    }
    method
}

/// Every cell of an experiment, in the order its results are reported.
///
/// # Examples
/// ```
/// use rlsp_lab::experiments::{cells, Experiment, Scale};
/// assert_eq!(cells(Experiment::Table1, Scale::Published).len(), 24);
/// assert_eq!(cells(Experiment::Horizon, Scale::Published).len(), 36);
/// assert_eq!(cells(Experiment::Combination, Scale::Published).len(), 60);
/// assert_eq!(cells(Experiment::Sampling, Scale::Published).len(), 66);
/// ```
pub fn cells(experiment: Experiment, scale: Scale) -> Vec<Cell> {
    let plan = match experiment {
        Experiment::Table1 => table1_plan(&Method::table1()),
        Experiment::Figure2 => figure2_plan(),
        Experiment::UniformPrior => uniform_prior_plan(),
        Experiment::Horizon => horizon_plan(),
        Experiment::Combination => combination_plan(),
        Experiment::Sampling => sampling_plan(),
        Experiment::HorizonChoice => return horizon_choice_cells(scale),
    };
    to_cells(experiment, plan, scale)
}

/// Table 1's RLSP from the known and from a uniform start, each at the true
/// H_A and with H_A chosen by [`rlsp::evaluation::choose_horizon`] (the
/// second of each pair). The search needs converged modes, so its cells
/// keep Table 1's 50 ascent steps at the smoke scale too.
fn horizon_choice_cells(scale: Scale) -> Vec<Cell> {
    let mut out = Vec::new();
    for &p in PROBLEM_NAMES.iter() {
        for initial in [None, Some(Initial::Uniform)] {
            let method = Method::Rlsp(RlspParams {
                initial,
                ..RlspParams::default()
            });
            for choose in [false, true] {
                let mut cell = to_cells(
                    Experiment::HorizonChoice,
                    vec![hard(p, method.clone())],
                    scale,
                )
                .remove(0);
                if choose {
                    cell.method = method.clone();
                    cell.choose_horizon = true;
                }
                out.push(cell);
            }
        }
    }
    out
}

/// The cells of Table 1 for the given methods (columns), problem by
/// problem: [`cells`]`(Experiment::Table1, ..)` with other methods than the
/// paper's four, AUP for instance.
///
/// # Examples
/// ```
/// use rlsp::evaluation::Method;
/// use rlsp_lab::experiments::{table1_cells, Scale};
/// let cells = table1_cells(&Method::all(), Scale::Published);
/// assert_eq!(cells.len(), 30);
/// assert_eq!(cells[3].method.name(), "aup");
/// ```
pub fn table1_cells(methods: &[Method], scale: Scale) -> Vec<Cell> {
    to_cells(Experiment::Table1, table1_plan(methods), scale)
}

/// Scales the planned cells of `experiment`.
fn to_cells(experiment: Experiment, plan: Vec<Planned>, scale: Scale) -> Vec<Cell> {
    plan.into_iter()
        .map(|(problem, method, evaluation, temperatures)| Cell {
            experiment,
            problem,
            method: scaled(method, scale),
            evaluation,
            temperatures: temperatures.to_vec(),
            trajectory: experiment == Experiment::Figure2,
            choose_horizon: false,
        })
        .collect()
}

/// One cell before scaling: problem, method, evaluation settings and the
/// temperatures it is scored at.
type Planned = (&'static str, Method, EvaluationParams, &'static [f64]);

/// Hard evaluation only.
const HARD: &[f64] = &[0.0];

/// A cell with the default evaluation, scored hard.
fn hard(problem: &'static str, method: Method) -> Planned {
    (problem, method, EvaluationParams::default(), HARD)
}

fn table1_plan(methods: &[Method]) -> Vec<Planned> {
    PROBLEM_NAMES
        .iter()
        .flat_map(|&p| methods.iter().map(move |m| hard(p, m.clone())))
        .collect()
}

fn figure2_plan() -> Vec<Planned> {
    PROBLEM_NAMES
        .iter()
        .flat_map(|&p| [Method::Spec, Method::Rlsp(RlspParams::default())].map(|m| hard(p, m)))
        .collect()
}

fn uniform_prior_plan() -> Vec<Planned> {
    PROBLEM_NAMES
        .iter()
        .flat_map(|&p| {
            [None, Some(Initial::Uniform)].map(|initial| {
                hard(
                    p,
                    Method::Rlsp(RlspParams {
                        initial,
                        ..RlspParams::default()
                    }),
                )
            })
        })
        .collect()
}

fn horizon_plan() -> Vec<Planned> {
    HORIZON_PROBLEMS
        .iter()
        .flat_map(|&p| {
            HORIZON_VALUES.iter().map(move |&h| {
                let method = Method::Rlsp(RlspParams {
                    initial: Some(Initial::Uniform),
                    horizon: Some(h),
                    inference: slow_ascent(),
                    ..RlspParams::default()
                });
                (
                    p,
                    method,
                    EvaluationParams::default(),
                    &SOFT_TEMPERATURES[..],
                )
            })
        })
        .collect()
}

fn combination_plan() -> Vec<Planned> {
    let mut out = Vec::new();
    for (p, h) in COMBINATION_PROBLEMS {
        // The robot plans over Alice's H_A + 1 states, with a living
        // reward of 1 per state (H_A + 1 in all).
        let evaluation = EvaluationParams {
            horizon_states: h + 1,
            ..EvaluationParams::default()
        };
        for combination in [Combination::Additive { weight: 1.0 }, Combination::Bayesian] {
            for std in COMBINATION_STDS {
                let method = Method::Rlsp(RlspParams {
                    horizon: Some(h),
                    prior_std: std,
                    combination,
                    inference: slow_ascent(),
                    ..RlspParams::default()
                });
                out.push((p, method, evaluation, &SOFT_TEMPERATURES[..]));
            }
        }
    }
    out
}

/// The chain's posterior mean, and gradient RLSP from the same seeds for
/// comparison; Table 1's settings otherwise.
fn sampling_plan() -> Vec<Planned> {
    PROBLEM_NAMES
        .iter()
        .flat_map(|&p| {
            SAMPLING_SEEDS
                .iter()
                .flat_map(move |&seed| {
                    [
                        Inference::Sampling(MetropolisHastingsParams {
                            seed,
                            ..MetropolisHastingsParams::default()
                        }),
                        Inference::GradientAscent(GradientAscentParams {
                            init: Init::Random { seed },
                            ..GradientAscentParams::default()
                        }),
                    ]
                    .map(|inference| {
                        hard(
                            p,
                            Method::Rlsp(RlspParams {
                                inference,
                                ..RlspParams::default()
                            }),
                        )
                    })
                })
                // NUTS at its defaults (4 chains, seed 0): one run per problem.
                .chain(std::iter::once(hard(
                    p,
                    Method::Rlsp(RlspParams {
                        inference: Inference::Nuts(NutsParams::default()),
                        ..RlspParams::default()
                    }),
                )))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_experiment_has_its_published_grid() {
        let n = |e| cells(e, Scale::Published).len();
        assert_eq!(n(Experiment::Table1), 24);
        assert_eq!(n(Experiment::Figure2), 12);
        assert_eq!(n(Experiment::UniformPrior), 12);
        assert_eq!(n(Experiment::Horizon), 36);
        assert_eq!(n(Experiment::Combination), 60);
        assert_eq!(n(Experiment::Sampling), 66);
        assert_eq!(n(Experiment::HorizonChoice), 24);
    }

    #[test]
    fn horizon_choice_pairs_the_true_and_the_chosen_horizon() {
        for scale in [Scale::Published, Scale::Smoke] {
            let cells = cells(Experiment::HorizonChoice, scale);
            for pair in cells.chunks(2) {
                assert!(!pair[0].choose_horizon && pair[1].choose_horizon);
                assert_eq!(pair[0].problem, pair[1].problem);
                let Method::Rlsp(p) = &pair[1].method else {
                    panic!("not RLSP")
                };
                let Inference::GradientAscent(a) = p.inference else {
                    panic!("not gradient ascent")
                };
                // The search keeps its converging ascent at every scale.
                assert_eq!(a.max_steps, 50);
            }
        }
    }

    #[test]
    fn combination_uses_the_appendix_d_settings() {
        for c in cells(Experiment::Combination, Scale::Published) {
            let Method::Rlsp(p) = &c.method else {
                panic!("not RLSP")
            };
            let h = p.horizon.unwrap();
            assert_eq!(c.evaluation.horizon_states, h + 1);
            assert_eq!(c.evaluation.living_reward, 1.0);
            let Inference::GradientAscent(a) = p.inference else {
                panic!("not gradient ascent")
            };
            assert_eq!(a.learning_rate, 0.001);
            assert_eq!(a.max_steps, 1000);
            assert_eq!(p.initial, None);
            assert_eq!(c.temperatures, SOFT_TEMPERATURES);
        }
    }

    #[test]
    fn smoke_caps_steps_only() {
        let a = cells(Experiment::Horizon, Scale::Published);
        let b = cells(Experiment::Horizon, Scale::Smoke);
        assert_eq!(a.len(), b.len());
        for (a, b) in a.iter().zip(&b) {
            let (Method::Rlsp(pa), Method::Rlsp(pb)) = (&a.method, &b.method) else {
                panic!("not RLSP")
            };
            let Inference::GradientAscent(a) = pb.inference else {
                panic!("not gradient ascent")
            };
            assert_eq!(a.max_steps, 1);
            assert_eq!(pa.horizon, pb.horizon);
        }
    }
}
