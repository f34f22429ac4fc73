//! The questions experiment (`rlsp reproduce queries`, docs/model.md
//! section 13): per problem, the robot's score after 0 to
//! [`QUERY_ROUNDS`] simulated answers for each acquisition rule and answer
//! seed, and the cautious robot's score without a question.

use crate::experiments::Scale;
use rlsp::evaluation::{EvaluationParams, Inference, Risk, RlspParams};
use rlsp::inference::NutsParams;
use rlsp::problems::Problem;
use rlsp::queries::{Acquisition, AskParams, Asking, QuestionKinds, SimulatedPerson};
use rlsp::Result;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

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
    /// Reruns of the inference (of the sessions' `reruns`, summed) that
    /// took the draws another session had run for the same replies so far
    /// ([`rlsp::queries::Asking::reused_runs`]; the sessions run on threads
    /// of their own, so every distinct set of replies is run once).
    pub reused_runs: usize,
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
    let jobs: Vec<(Acquisition, u64)> = Acquisition::ALL
        .iter()
        .flat_map(|&a| seeds.iter().map(move |&s| (a, s)))
        .collect();
    let scope = rlsp::memory::Scope::current();
    let sessions = on_session_threads(&jobs, |&(acquisition, seed)| {
        scope.run(|| {
            let mut session = start.restart(AskParams {
                acquisition,
                seed,
                ..params
            })?;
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
            session.run(
                rounds,
                |q| {
                    let mut p = [0.0; 3];
                    q.question.probabilities(&truth, &params.model, &mut p);
                    record.ease.push(p.iter().copied().fold(0.0, f64::max));
                    record.kinds.push(match q.question {
                        rlsp::inference::Question::Compare { .. } => "comparison",
                        rlsp::inference::Question::Feature { .. } => "feature",
                    });
                    Ok::<_, rlsp::RlspError>(person.reply(&q.question))
                },
                |_, _| {},
            )?;
            for round in session.rounds() {
                record.reruns += usize::from(round.resampled);
                record.scores.push(round.score.unwrap_or(f64::NAN));
            }
            Ok(record)
        })
    })?;
    Ok(ProblemRecord {
        problem: problem.name.clone(),
        mean_score: start.initial_score().unwrap_or(f64::NAN),
        cautious_score,
        sessions,
        reused_runs: start.reused_runs(),
    })
}

/// `f` of every job, in the jobs' order, run on threads of their own (as
/// many as rayon's), whose parallel work goes to rayon's global pool.
/// Not on rayon's workers: there two sessions that reach the same answers
/// at once would both run NUTS (see `rlsp::queries`' reruns); from
/// threads of their own the second waits for the first's draws, so each
/// distinct run is made once.
///
/// # Errors
/// The first job's error, in the jobs' order.
fn on_session_threads<J: Sync, T: Send>(
    jobs: &[J],
    f: impl Fn(&J) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<Result<T>>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..rayon::current_num_threads().min(jobs.len()) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                let result = f(job);
                *results[i].lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
            });
        }
    });
    results
        .into_iter()
        .map(|r| {
            r.into_inner()
                .unwrap_or_else(PoisonError::into_inner)
                .expect("every job ran")
        })
        .collect()
}

impl SessionRecord {
    /// The score after `k` questions (the last one reached if the session
    /// stopped early).
    pub fn score_after(&self, k: usize) -> f64 {
        self.scores[k.min(self.scores.len() - 1)]
    }
}

/// What the report states, computed from the records.
#[derive(Clone, Debug, PartialEq)]
pub struct QuerySummary {
    /// The most questions any session asked.
    pub rounds: usize,
    /// Per acquisition rule (in [`Acquisition::ALL`] order), the mean
    /// regret (1 - score) over problems and seeds after 0..=rounds
    /// questions.
    pub mean_regret: Vec<(Acquisition, Vec<f64>)>,
    /// The cautious robot's mean regret over the problems, no question.
    pub cautious_regret: f64,
    /// Per problem and rule, the mean score over seeds after 0..=rounds.
    pub scores: Vec<(String, Acquisition, Vec<f64>)>,
    /// Per rule, the mean over its questions of theta_true's probability
    /// of the likeliest reply, and the share of feature questions.
    pub ease: Vec<(Acquisition, f64, f64)>,
    /// (problem, rule, questions) where RLSP succeeded without a question
    /// (score at least 0.95) and the mean score after the questions is
    /// below it.
    pub lowered: Vec<(String, Acquisition, usize)>,
}

/// Summarises the experiment's records.
pub fn summarize(records: &[ProblemRecord]) -> QuerySummary {
    let rounds = records
        .iter()
        .flat_map(|r| &r.sessions)
        .map(|s| s.scores.len() - 1)
        .max()
        .unwrap_or(0);
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len().max(1) as f64;
    let mut scores = Vec::new();
    let mut lowered = Vec::new();
    for r in records {
        for a in Acquisition::ALL {
            let sessions: Vec<&SessionRecord> =
                r.sessions.iter().filter(|s| s.acquisition == a).collect();
            let by_k: Vec<f64> = (0..=rounds)
                .map(|k| {
                    mean(
                        &sessions
                            .iter()
                            .map(|s| s.score_after(k))
                            .collect::<Vec<_>>(),
                    )
                })
                .collect();
            if r.mean_score >= 0.95 {
                for (k, &s) in by_k.iter().enumerate().skip(1) {
                    if s < r.mean_score - 1e-9 {
                        lowered.push((r.problem.clone(), a, k));
                    }
                }
            }
            scores.push((r.problem.clone(), a, by_k));
        }
    }
    let mean_regret = Acquisition::ALL
        .iter()
        .map(|&a| {
            let rows: Vec<&Vec<f64>> = scores
                .iter()
                .filter(|(_, b, _)| *b == a)
                .map(|(_, _, s)| s)
                .collect();
            let regret = (0..=rounds)
                .map(|k| 1.0 - mean(&rows.iter().map(|s| s[k]).collect::<Vec<_>>()))
                .collect();
            (a, regret)
        })
        .collect();
    let ease = Acquisition::ALL
        .iter()
        .map(|&a| {
            let sessions = records
                .iter()
                .flat_map(|r| &r.sessions)
                .filter(|s| s.acquisition == a);
            let (mut e, mut features, mut n) = (0.0, 0.0, 0.0);
            for s in sessions {
                for (x, kind) in s.ease.iter().zip(&s.kinds) {
                    e += x;
                    features += f64::from(u8::from(*kind == "feature"));
                    n += 1.0;
                }
            }
            (a, e / f64::max(n, 1.0), features / f64::max(n, 1.0))
        })
        .collect();
    QuerySummary {
        rounds,
        mean_regret,
        cautious_regret: 1.0 - mean(&records.iter().map(|r| r.cautious_score).collect::<Vec<_>>()),
        scores,
        ease,
        lowered,
    }
}
