//! When the state is silent: ask the person the question worth most
//! (docs/model.md section 13).
//!
//! An [`Asking`] session holds the robot's belief (weighted posterior
//! draws of theta_Alice), proposes questions, and takes replies:
//!
//! 1. Candidates come from the posterior itself: the outcomes of the
//!    robot's plans for the posterior mean and for draws spread through it
//!    (the choices it is torn between), compared in pairs, and, if asked
//!    for, one question per feature about its sign.
//! 2. An [`Acquisition`] rule values each candidate; the best is asked.
//! 3. A reply is a likelihood term ([`crate::inference::Answers`]): the
//!    draws are reweighted by it while their effective sample size stays
//!    at least [`AskParams::min_ess`] of the draws, and the inference runs
//!    again on the posterior with every reply so far when it does not.
//! 4. After each reply the robot plans for the new posterior (or
//!    cautiously, with the RLSP settings' [`crate::evaluation::Risk`]) and
//!    its score is measured with theta_true.

mod acquisition;
mod belief;
pub mod log;
mod params;
mod replies;
mod reruns;
mod round;
pub mod study;
pub mod words;

pub use acquisition::{values as acquisition_values, Acquisition};
pub use belief::{Belief, FeatureSummary};
use params::check_params;
pub use params::{AskParams, QuestionKinds};
#[cfg(test)]
pub(crate) use replies::simulated_reply;
pub use replies::{parse_reply, reply_help, SimulatedPerson};
pub use round::{Query, Round};
pub use study::{Study, CANNOT_TELL};
pub use words::{feature_meaning, outcome_words, CountWords};

use crate::error::{invalid, Result, RlspError};
use crate::evaluation::{
    evaluate, posterior_draws, EvaluationParams, Inference, Method, Outcome, Planner, Risk,
    RlspParams, LAPLACE_DRAWS,
};
use crate::inference::{AnswerModel, Answered, Answers, Question};
use crate::problems::Problem;
use crate::Opt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use reruns::Reruns;
use std::sync::Arc;
use words::Wording;

/// A session of questions to the person about her reward.
#[derive(Clone, Debug)]
pub struct Asking<'p> {
    problem: &'p Problem,
    rlsp: RlspParams,
    params: AskParams,
    planner: Planner<'p>,
    belief: Belief,
    /// The belief before any reply.
    first: Belief,
    offset: Vec<f64>,
    scale: f64,
    answered: Vec<Answered>,
    rounds: Vec<Round>,
    /// theta_true's best achieved return, if the problem has theta_true.
    best: Option<f64>,
    living: f64,
    initial_score: Option<f64>,
    rng: ChaCha8Rng,
    /// What the problem's features are, for the questions' texts.
    wording: Arc<Wording>,
    /// The inference's draws for every set of replies run so far, and the
    /// candidate plans made, shared with the sessions restarted from this
    /// one (kept only once one is).
    reruns: Arc<Reruns>,
}

impl<'p> Asking<'p> {
    /// Runs RLSP's inference (which must give posterior draws: NUTS,
    /// Laplace or the random walk) and starts a session on its posterior.
    /// The robot plans hard (robot temperature 0).
    ///
    /// # Errors
    /// Gradient ascent, a robot temperature other than 0, bad settings,
    /// and the inference's errors.
    pub fn new(
        problem: &'p Problem,
        rlsp: &RlspParams,
        evaluation: &EvaluationParams,
        params: AskParams,
    ) -> Result<Self> {
        check_params(&params)?;
        if matches!(rlsp.inference, Inference::GradientAscent(_)) {
            return Err(invalid(
                Opt::Inference,
                "nuts, laplace or sampling (questions need the posterior's draws)",
                "gradient",
            )
            .into());
        }
        if evaluation.temperature != 0.0 {
            return Err(invalid(
                Opt::RobotTemperature,
                "0 (the robot plans hard when it asks)",
                evaluation.temperature,
            )
            .into());
        }
        let planner = Planner::new(problem, evaluation)?;
        let (offset, scale) = rlsp.combination.as_affine(&problem.theta_spec);
        let draws = draws_of(problem, rlsp, None, None)?;
        let best = match problem.true_theta() {
            Ok(t) => Some(evaluate(problem, &Method::Theta(t.to_vec()), evaluation)?.achieved),
            Err(_) => None,
        };
        let belief = Belief::new(draws, &offset, scale)?;
        let mut session = Self {
            problem,
            rlsp: rlsp.clone(),
            params,
            planner,
            first: belief.clone(),
            belief,
            offset,
            scale,
            answered: Vec::new(),
            rounds: Vec::new(),
            best,
            living: evaluation.living_reward * evaluation.horizon_states as f64,
            initial_score: None,
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            wording: Arc::new(Wording::new(problem)),
            reruns: Arc::default(),
        };
        session.initial_score = session.score()?;
        Ok(session)
    }

    /// A fresh session on the same first posterior (the inference is not
    /// run again) with other settings: no rounds, the belief as
    /// [`Asking::new`] left it.
    ///
    /// # Errors
    /// Settings out of range (as [`Asking::new`]).
    pub fn restart(&self, params: AskParams) -> Result<Self> {
        check_params(&params)?;
        let mut s = self.clone();
        // A rerun starts warm from the belief, which depends on when the
        // earlier reruns happened (`min_ess`): sessions share draws only
        // where that is the same.
        if params.min_ess == self.params.min_ess {
            self.reruns.share();
        } else {
            s.reruns = Arc::default();
        }
        s.params = params;
        s.rng = ChaCha8Rng::seed_from_u64(params.seed);
        s.answered.clear();
        s.rounds.clear();
        s.belief = self.first.clone();
        Ok(s)
    }

    /// The robot's score before any question.
    pub fn initial_score(&self) -> Option<f64> {
        self.initial_score
    }

    /// How many times, over this session, the start it was restarted from
    /// and every session restarted from that start, a reply's rerun of the
    /// inference found the draws another of them had run for the same
    /// replies so far (the draws are the same either way), instead of
    /// running it (or waited for another's run of them). Sessions on
    /// threads of their own share every run; on rayon's workers two
    /// sessions reaching the same replies at the same moment both run it,
    /// and the count depends on the threads' timing. Only restarted
    /// families keep draws.
    pub fn reused_runs(&self) -> usize {
        self.reruns.hits()
    }

    /// The rounds so far.
    pub fn rounds(&self) -> &[Round] {
        &self.rounds
    }

    /// The current belief.
    pub fn belief(&self) -> &Belief {
        &self.belief
    }

    /// The session's settings.
    pub fn params(&self) -> &AskParams {
        &self.params
    }

    /// The plan the robot would follow now: for the posterior mean of the
    /// draws (for the Laplace approximation, the mean of its draws, within
    /// Monte-Carlo error of the mode `evaluate` plans for), or the
    /// cautious one when the RLSP settings' risk asks for it.
    ///
    /// # Errors
    /// Planning errors.
    pub fn plan(&self) -> Result<Outcome> {
        self.plan_for(self.rlsp.risk)
    }

    /// The plan for the current draws under `risk`.
    fn plan_for(&self, risk: Risk) -> Result<Outcome> {
        match risk {
            Risk::Mean => self.planner.plan(&self.belief.mean_person()),
            risk => Ok(crate::evaluation::risk::risk_choice(
                &self.planner,
                self.belief.person(),
                self.belief.weights(),
                risk,
            )?
            .outcome),
        }
    }

    /// The score of `risk`'s plan against theta_true, by the evaluation
    /// protocol (`None` without theta_true).
    fn score_for(&self, risk: Risk) -> Result<Option<f64>> {
        let Some(best) = self.best else {
            return Ok(None);
        };
        let truth = self.problem.true_theta()?;
        Ok(Some(
            (self.plan_for(risk)?.value(truth) + self.living) / best,
        ))
    }

    /// The score of [`Asking::plan`] against theta_true (`None` without
    /// one).
    ///
    /// # Errors
    /// Planning errors.
    pub fn score(&self) -> Result<Option<f64>> {
        self.score_for(self.rlsp.risk)
    }

    /// The score of the cautious robot's plan for `risk` across the
    /// current draws (`None` without theta_true).
    ///
    /// # Errors
    /// Planning errors.
    pub fn cautious_score(&self, risk: Risk) -> Result<Option<f64>> {
        self.score_for(risk)
    }

    /// The candidate questions with their values, in the order they were
    /// generated (a tie goes to the earlier).
    ///
    /// # Errors
    /// Planning errors.
    pub fn candidates(&mut self) -> Result<Vec<Query>> {
        let mut queries = Vec::new();
        let d = self.offset.len();
        if self.params.questions != QuestionKinds::Features {
            let mut thetas = vec![self.belief.mean_person()];
            for i in
                crate::evaluation::plans::systematic(self.belief.weights(), self.params.plan_draws)
            {
                thetas.push(self.belief.person_row(i).to_vec());
            }
            let planner = &self.planner;
            let plans = self.reruns.plans(&thetas, || {
                Ok(planner
                    .distinct_plans(&thetas)?
                    .into_iter()
                    .map(Arc::new)
                    .collect())
            })?;
            'pairs: for i in 0..plans.len() {
                for j in i + 1..plans.len() {
                    if queries.len() >= self.params.candidates {
                        break 'pairs;
                    }
                    queries.push(self.comparison(&plans[i], &plans[j]));
                }
            }
        }
        if self.params.questions != QuestionKinds::Comparisons {
            for f in 0..d {
                queries.push(Query {
                    question: Question::Feature { feature: f },
                    text: self.wording.feature_question(self.problem, f),
                    outcomes: None,
                    value: 0.0,
                });
            }
        }
        let questions: Vec<Question> = queries.iter().map(|q| q.question.clone()).collect();
        for (q, v) in queries.iter_mut().zip(self.values(&questions)?) {
            q.value = v;
        }
        Ok(queries)
    }

    /// The session's acquisition rule's value of each question under the
    /// current belief.
    ///
    /// # Errors
    /// Planning errors (EVOI).
    pub fn values(&mut self, questions: &[Question]) -> Result<Vec<f64>> {
        acquisition_values(
            self.params.acquisition,
            &self.belief,
            questions,
            &self.planner,
            &self.params.model,
            &mut self.rng,
        )
    }

    /// The question worth most now; `None` when there is no candidate (the
    /// robot's plans agree under every draw it planned for, and no feature
    /// questions are allowed).
    ///
    /// # Errors
    /// Planning errors.
    pub fn next_query(&mut self) -> Result<Option<Query>> {
        let mut best: Option<Query> = None;
        for q in self.candidates()? {
            if best.as_ref().is_none_or(|b| q.value > b.value) {
                best = Some(q);
            }
        }
        Ok(best)
    }

    /// Asks up to `n` questions: each time the question worth most, its
    /// reply from `reply`, the update; `on_round` sees each round as it
    /// ends, with its index among this call's rounds (from 0). A reply
    /// closure that cannot fail names its error type:
    /// `|q| Ok::<_, RlspError>(person.reply(&q.question))`. Returns `Ok(false)` when it stopped early with no question
    /// left worth asking (the robot's plans agree), `Ok(true)` after `n`.
    /// On an error (a reply refused, the inference failing when it runs
    /// again) the rounds before it stay in the session.
    ///
    /// # Errors
    /// The first error of `reply` or of the session's own steps.
    pub fn run<E: From<RlspError>>(
        &mut self,
        n: usize,
        mut reply: impl FnMut(&Query) -> std::result::Result<usize, E>,
        mut on_round: impl FnMut(usize, &Round),
    ) -> std::result::Result<bool, E> {
        for k in 0..n {
            let Some(query) = self.next_query()? else {
                return Ok(false);
            };
            let r = reply(&query)?;
            let round = self.answer(query, r)?;
            on_round(k, round);
        }
        Ok(true)
    }

    /// Takes the person's reply to `query`, updates the belief and
    /// re-plans.
    ///
    /// # Errors
    /// A reply index out of range, the inference's errors when it runs
    /// again, planning errors.
    pub(crate) fn answer(&mut self, query: Query, reply: usize) -> Result<&Round> {
        query.question.check(self.offset.len())?;
        let n = query.replies().len();
        if reply >= n {
            return Err(invalid(Opt::Answers, format!("a reply below {n}"), reply).into());
        }
        let model = self.params.model;
        let before = self.belief.clone();
        match self.take(query, reply, &model) {
            Ok(()) => Ok(self.rounds.last().expect("just pushed")),
            Err(e) => {
                // The session stays as it was before this reply.
                self.answered.truncate(self.rounds.len());
                self.belief = before;
                Err(e)
            }
        }
    }

    /// [`Asking::answer`]'s update, which its caller undoes on an error.
    fn take(&mut self, query: Query, reply: usize, model: &AnswerModel) -> Result<()> {
        let model = *model;
        let probability = self.belief.reweight(&query.question, reply, &model);
        self.answered.push(Answered {
            question: query.question.clone(),
            reply,
        });
        let threshold = self.params.min_ess * self.belief.len() as f64;
        let resampled = probability == 0.0 || self.belief.ess() < threshold;
        if resampled {
            let answers = Answers {
                offset: self.offset.clone(),
                scale: self.scale,
                model,
                answered: self.answered.clone(),
            };
            // NUTS reruns warm, from the reweighted draws: they already
            // lie near the new posterior.
            let chains = match self.rlsp.inference {
                Inference::Nuts(n) => n.chains,
                _ => 1,
            };
            // Not where the reply ruled out every draw, nor where a handful
            // keep the weight: then the draws are no guide to where the new
            // posterior lies, and the chains start cold.
            let warm = if probability > 0.0 && self.belief.ess() >= 2.0 * chains as f64 {
                self.belief.warm_start(chains)
            } else {
                None
            };
            let draws = self.reruns.draws(answers, |a| {
                draws_of(self.problem, &self.rlsp, Some(a.clone()), warm.as_ref())
            })?;
            self.belief = Belief::new(draws.to_vec(), &self.offset, self.scale)?;
        }
        let round = Round {
            query,
            reply,
            probability,
            score: self.score()?,
            posterior: self.belief.summary(self.problem.mdp().feature_names()),
            ess: self.belief.ess(),
            resampled,
        };
        self.rounds.push(round);
        Ok(())
    }

    fn comparison(&self, a: &Arc<Outcome>, b: &Arc<Outcome>) -> Query {
        let difference: Vec<f64> = a
            .features
            .iter()
            .zip(&b.features)
            .map(|(x, y)| x - y)
            .collect();
        let text = self.wording.comparison(self.problem, a, b);
        Query {
            question: Question::Compare { difference },
            text,
            outcomes: Some([Arc::clone(a), Arc::clone(b)]),
            value: 0.0,
        }
    }
}

/// The posterior draws of theta_Alice RLSP's inference gives, with the
/// answers so far as a likelihood term.
fn draws_of(
    problem: &Problem,
    rlsp: &RlspParams,
    answers: Option<Answers>,
    warm: Option<&crate::inference::WarmStart>,
) -> Result<Vec<f64>> {
    let outcome = crate::evaluation::infer_warm(problem, rlsp, answers, warm)?;
    posterior_draws(&outcome, LAPLACE_DRAWS, 0).ok_or_else(|| {
        invalid(
            Opt::Inference,
            "nuts, laplace or sampling (questions need the posterior's draws)",
            "gradient",
        )
        .into()
    })
}

#[cfg(test)]
mod tests;
