//! The questions experiment (`rlsp reproduce queries`, docs/model.md
//! section 13): per problem, the robot's score after 0 to
//! [`QUERY_ROUNDS`] simulated answers for each acquisition rule and answer
//! seed, and the cautious robot's score without a question.

use super::{Acquisition, AskParams, Asking, QuestionKinds, SimulatedPerson};
use crate::error::Result;
use crate::evaluation::{EvaluationParams, Inference, Risk, RlspParams};
use crate::experiments::Scale;
use crate::inference::NutsParams;
use crate::options::Choice;
use crate::problems::Problem;
use rayon::prelude::*;

/// Questions per session.
pub const QUERY_ROUNDS: usize = 5;

/// Seeds of the simulated answers.
pub const ANSWER_SEEDS: [u64; 5] = [0, 1, 2, 3, 4];

/// The cautious robot's risk in the experiment.
pub const EXPERIMENT_RISK: Risk = Risk::Cvar(0.1);

/// One session of simulated answers: the score after each question.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionRecord {
    /// The problem's name.
    pub problem: String,
    /// The acquisition rule.
    pub acquisition: Acquisition,
    /// The answers' seed.
    pub seed: u64,
    /// The score after 0, 1, .. questions (`scores[0]` before any); shorter
    /// than `QUERY_ROUNDS + 1` if the robot ran out of questions, in which
    /// case its last score stands.
    pub scores: Vec<f64>,
    /// Per question, theta_true's probability of its likeliest reply: how
    /// easy the question is for the person.
    pub ease: Vec<f64>,
    /// Per question, its kind: `comparison` or `feature`.
    pub kinds: Vec<&'static str>,
    /// Times the inference ran again.
    pub reruns: usize,
}

/// One problem's results.
#[derive(Clone, Debug, PartialEq)]
pub struct ProblemRecord {
    /// The problem's name.
    pub problem: String,
    /// RLSP's score planning for the posterior mean (no question).
    pub mean_score: f64,
    /// The cautious robot's score ([`EXPERIMENT_RISK`]), no question.
    pub cautious_score: f64,
    /// Every session.
    pub sessions: Vec<SessionRecord>,
}

/// The RLSP settings of the experiment: NUTS, 4 chains of 500 draws after
/// 500 of warm-up (20 and 20 at the smoke scale).
pub fn experiment_rlsp(scale: Scale) -> RlspParams {
    let n = match scale {
        Scale::Published => 500,
        Scale::Smoke => 20,
    };
    RlspParams {
        inference: Inference::Nuts(NutsParams {
            draws: n,
            tune: n,
            ..NutsParams::default()
        }),
        ..RlspParams::default()
    }
}

/// Runs the experiment on one problem: the inference once, then every
/// acquisition rule with every answer seed (one seed and two questions at
/// the smoke scale), in parallel.
///
/// # Errors
/// Inference and planning errors; a problem without theta_true.
pub fn run_problem(problem: &Problem, scale: Scale) -> Result<ProblemRecord> {
    let eval = EvaluationParams::default();
    let rlsp = experiment_rlsp(scale);
    let (rounds, seeds): (usize, &[u64]) = match scale {
        Scale::Published => (QUERY_ROUNDS, &ANSWER_SEEDS),
        Scale::Smoke => (2, &ANSWER_SEEDS[..1]),
    };
    let params = AskParams {
        questions: QuestionKinds::Both,
        ..AskParams::default()
    };
    let start = Asking::new(problem, &rlsp, &eval, params)?;
    let cautious_score = start.cautious_score(EXPERIMENT_RISK)?.unwrap_or(f64::NAN);
    let truth = problem.true_theta()?.to_vec();
    let jobs: Vec<(Acquisition, u64)> = Acquisition::VALUES
        .iter()
        .flat_map(|&(_, a)| seeds.iter().map(move |&s| (a, s)))
        .collect();
    let scope = crate::memory::Scope::current();
    let sessions = jobs
        .par_iter()
        .map(|&(acquisition, seed)| {
            scope.run(|| {
                let mut session = start.restart(AskParams {
                    acquisition,
                    seed,
                    ..params
                });
                let mut person = SimulatedPerson::new(truth.clone(), params.model, seed);
                let mut record = SessionRecord {
                    problem: problem.name.clone(),
                    acquisition,
                    seed,
                    scores: vec![start.initial_score().unwrap_or(f64::NAN)],
                    ease: Vec::new(),
                    kinds: Vec::new(),
                    reruns: 0,
                };
                for _ in 0..rounds {
                    let Some(q) = session.next_query()? else {
                        break;
                    };
                    let mut p = [0.0; 3];
                    q.question.probabilities(&truth, &params.model, &mut p);
                    record.ease.push(p.iter().copied().fold(0.0, f64::max));
                    record.kinds.push(match q.question {
                        crate::inference::Question::Compare { .. } => "comparison",
                        crate::inference::Question::Feature { .. } => "feature",
                    });
                    let reply = person.reply(&q.question);
                    let round = session.answer(q, reply)?;
                    record.reruns += usize::from(round.resampled);
                    record.scores.push(round.score.unwrap_or(f64::NAN));
                }
                Ok(record)
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(ProblemRecord {
        problem: problem.name.clone(),
        mean_score: start.initial_score().unwrap_or(f64::NAN),
        cautious_score,
        sessions,
    })
}

impl SessionRecord {
    /// The score after `k` questions (the last one reached if the session
    /// stopped early).
    pub fn score_after(&self, k: usize) -> f64 {
        self.scores[k.min(self.scores.len() - 1)]
    }
}
