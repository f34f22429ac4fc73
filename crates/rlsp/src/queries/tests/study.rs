//! A study driven one reply at a time (queries::study) and its answer log
//! (queries::log): the same questions as a session run from inside, "cannot
//! tell" sets a question aside, a replayed log gives the same session, and
//! a log's answers are the likelihood terms a session's are.

use crate::evaluation::{infer_with_answers, EvaluationParams, Inference, RlspParams};
use crate::inference::{AnswerModel, NutsParams};
use crate::queries::log::{AnswerLog, LogHeader, LogWriter, LoggedAnswer};
use crate::queries::{AskParams, Asking, SimulatedPerson, Study, CANNOT_TELL};
use crate::{Opt, Problem, RlspError};

fn nuts(draws: usize) -> RlspParams {
    RlspParams {
        inference: Inference::Nuts(NutsParams {
            draws,
            tune: draws,
            ..NutsParams::default()
        }),
        ..RlspParams::default()
    }
}

fn keep(_: &crate::queries::study::Reply<'_>) -> Result<(), RlspError> {
    Ok(())
}

#[test]
fn a_study_asks_what_the_session_asks_and_its_log_replays_it() {
    let p = Problem::by_name("room/far-vase").unwrap();
    let eval = EvaluationParams::default();
    let params = AskParams {
        seed: 4,
        ..AskParams::default()
    };
    let first = Asking::new(&p, &nuts(100), &eval, params).unwrap();
    let truth = p.true_theta().unwrap().to_vec();

    // From inside, with the simulated person.
    let mut inside = first.restart(params).unwrap();
    let mut person = SimulatedPerson::new(truth.clone(), params.model, 4);
    inside
        .run(
            3,
            |q| Ok::<_, RlspError>(person.reply(&q.question)),
            |_, _| {},
        )
        .unwrap();

    // From outside, one reply word at a time, each logged.
    let dir = std::env::temp_dir().join(format!("rlsp-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("answers.jsonl");
    let _ = std::fs::remove_file(&path);
    let header = LogHeader {
        problem: p.name.clone(),
        features: p.mdp().feature_names().to_vec(),
        queries: 3,
        seed: 4,
    };
    let mut log = LogWriter::create(&path, &header).unwrap();
    let mut study = Study::new(first.restart(params).unwrap(), 3).unwrap();
    let mut person = SimulatedPerson::new(truth, params.model, 4);
    while let Some(q) = study.pending() {
        let reply = q.replies()[person.reply(&q.question)];
        study
            .reply(reply, |r| {
                log.write(&LoggedAnswer {
                    line: 0,
                    session: 1,
                    round: r.round,
                    question: r.query.text.clone(),
                    kind: r.query.question.clone(),
                    choice: r.choice.to_string(),
                    time: 0.0,
                })
            })
            .unwrap();
    }
    assert!(study.done() && !study.stopped_early());
    assert_eq!(study.asking().rounds(), inside.rounds());

    // Refused replies change nothing.
    let e = study.reply("A", keep).unwrap_err();
    assert_eq!(e.option(), Some(Opt::Answers), "{e}");

    // The log read back replays into the same session.
    let read = AnswerLog::read(&path, Opt::Log).unwrap();
    assert_eq!(read.header, header);
    assert_eq!(read.answers.len(), 3);
    read.check_problem(&p, Opt::Log).unwrap();
    let mut again = Study::new(first.restart(params).unwrap(), 3).unwrap();
    again.replay(&path, &read.session(1)).unwrap();
    assert_eq!(again.asking().rounds(), inside.rounds());
    assert!(again.done());
    // One reply too many, or to another question, is refused.
    let mut short = Study::new(first.restart(params).unwrap(), 1).unwrap();
    let e = short.replay(&path, &read.session(1)).unwrap_err();
    assert_eq!(e.option(), Some(Opt::Log), "{e}");
    let other = Problem::by_name("room/default").unwrap();
    assert!(read.check_problem(&other, Opt::Log).is_err());

    // The log's answers are the likelihood terms the session's are: the
    // inference with them equals the session's own rerun with its replies.
    let (offset, scale) = nuts(100).combination.as_affine(&p.theta_spec);
    let logged = read.answers(offset.clone(), scale, AnswerModel::default());
    assert_eq!(logged.answered.len(), 3);
    let with_log = RlspParams {
        answers: Some(logged.clone()),
        ..nuts(100)
    };
    let a = infer_with_answers(&p, &with_log, None).unwrap();
    let b = infer_with_answers(&p, &nuts(100), Some(logged)).unwrap();
    assert_eq!(a.theta(), b.theta());
    let none = infer_with_answers(&p, &nuts(100), None).unwrap();
    assert_ne!(a.theta(), none.theta());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cannot_tell_sets_the_question_aside_and_asks_another() {
    let p = Problem::by_name("room/far-vase").unwrap();
    let eval = EvaluationParams::default();
    let params = AskParams::default();
    let first = Asking::new(&p, &nuts(100), &eval, params).unwrap();
    let mut study = Study::new(first.restart(params).unwrap(), 2).unwrap();
    let asked = study.pending().unwrap().clone();
    study.reply("Cannot-Tell", keep).unwrap();
    assert_eq!(study.answered(), 0, "a skip is not an answer");
    assert_eq!(study.skipped(), std::slice::from_ref(&asked));
    let next = study.pending().unwrap();
    assert_ne!(next.question, asked.question);
    assert_eq!(study.asking().belief(), first.belief(), "nothing learnt");
    // Unknown words are refused with the replies allowed.
    let e = study.reply("maybe", keep).unwrap_err().to_string();
    assert!(e.contains(CANNOT_TELL) && e.contains("maybe"), "{e}");
}

/// NUTS rerun warm (from the earlier posterior's draws, a fifth of the
/// warm-up) samples the same posterior as a cold run: the means agree
/// within Monte Carlo error (each mean's standard error from its bulk
/// effective sample size), the chains mix (R-hat), and the warm run needs
/// fewer gradients.
#[test]
fn a_warm_rerun_samples_what_a_cold_one_does() {
    use crate::evaluation::{infer_warm, InferenceOutcome};
    use crate::inference::{Answered, Answers, Question, WarmStart};
    let p = Problem::by_name("room/far-vase").unwrap();
    let params = nuts(1000);
    let InferenceOutcome::Nuts { chains: first, .. } = infer_warm(&p, &params, None, None).unwrap()
    else {
        panic!("nuts")
    };
    let (offset, scale) = params.combination.as_affine(&p.theta_spec);
    // She prefers the path that leaves the vase alone, twice.
    let answers = Answers {
        offset,
        scale,
        model: AnswerModel::default(),
        answered: vec![
            Answered {
                question: Question::Compare {
                    difference: vec![17.0, 0.0, -19.0, 16.0],
                },
                reply: 1,
            },
            Answered {
                question: Question::Feature { feature: 0 },
                reply: 1,
            },
        ],
    };
    let s = first.summary();
    let d = p.mdp().n_features();
    let values = first.values;
    let per_chain = first.n_draws * d;
    let warm = WarmStart {
        centre: s.mean.clone(),
        scale: s.std.clone(),
        starts: (0..first.n_chains)
            .map(|c| values[(c + 1) * per_chain - d..(c + 1) * per_chain].to_vec())
            .collect(),
        step_size: None,
    };
    let run = |warm: Option<&WarmStart>| match infer_warm(&p, &params, Some(answers.clone()), warm)
        .unwrap()
    {
        InferenceOutcome::Nuts { chains, .. } => chains,
        _ => panic!("nuts"),
    };
    let cold = run(None);
    let hot = run(Some(&warm));
    let (c, h) = (cold.summary(), hot.summary());
    for j in 0..d {
        let se = (c.std[j].powi(2) / c.ess_bulk[j] + h.std[j].powi(2) / h.ess_bulk[j]).sqrt();
        assert!(
            (c.mean[j] - h.mean[j]).abs() < 4.0 * se,
            "feature {j}: cold {} warm {} (se {se})",
            c.mean[j],
            h.mean[j]
        );
        assert!(h.rhat[j] < 1.05, "feature {j}: R-hat {}", h.rhat[j]);
        assert!(
            (h.std[j] / c.std[j] - 1.0).abs() < 0.25,
            "feature {j}: spread"
        );
    }
    // The answers moved the posterior (the test could tell a warm run that
    // ignored them).
    assert!(
        c.mean[0] < s.mean[0] - 0.05,
        "{} vs {}",
        c.mean[0],
        s.mean[0]
    );
    let se = (h.std[0].powi(2) / h.ess_bulk[0]).sqrt();
    assert!(
        (h.mean[0] - s.mean[0]).abs() > 8.0 * se,
        "the warm run moved with the answers: {} vs {} (se {se})",
        h.mean[0],
        s.mean[0]
    );
    assert!(hot.gradient_evaluations < cold.gradient_evaluations);
}

/// A session that runs the inference again on every reply (least
/// effective sample size 1) reruns warm, from its reweighted draws: the
/// posterior after the reply is a cold run's with the same reply, within
/// Monte Carlo error.
#[test]
fn a_session_reruns_warm_on_the_posterior_a_cold_run_samples() {
    use crate::evaluation::{infer_with_answers, InferenceOutcome};
    use crate::inference::{Answered, Answers};
    let p = Problem::by_name("room/far-vase").unwrap();
    let eval = EvaluationParams::default();
    let rlsp = nuts(1000);
    let params = AskParams {
        min_ess: 1.0,
        ..AskParams::default()
    };
    let mut session = Asking::new(&p, &rlsp, &eval, params).unwrap();
    let before = session.belief().summary(p.mdp().feature_names());
    let query = session.next_query().unwrap().unwrap();
    let question = query.question.clone();
    let round = session.answer(query, 1).unwrap().clone();
    assert!(round.resampled, "min_ess 1 reruns on every reply");
    let warm = session.belief().summary(p.mdp().feature_names());
    let (offset, scale) = rlsp.combination.as_affine(&p.theta_spec);
    let answers = Answers {
        offset,
        scale,
        model: params.model,
        answered: vec![Answered { question, reply: 1 }],
    };
    let InferenceOutcome::Nuts { chains, .. } =
        infer_with_answers(&p, &rlsp, Some(answers)).unwrap()
    else {
        panic!("nuts")
    };
    let cold = chains.summary();
    let mut moved = false;
    for (j, w) in warm.iter().enumerate() {
        // Each mean's standard error from the cold run's effective sample
        // size (the warm run's draws are as many, as well mixed).
        let se = (2.0 * cold.std[j].powi(2) / cold.ess_bulk[j]).sqrt();
        assert!(
            (w.mean - cold.mean[j]).abs() < 4.0 * se,
            "{}: warm {} cold {} (se {se})",
            w.feature,
            w.mean,
            cold.mean[j]
        );
        assert!(
            (w.std / cold.std[j] - 1.0).abs() < 0.25,
            "{}: spread",
            w.feature
        );
        moved |= (w.mean - before[j].mean).abs() > 8.0 * se;
    }
    assert!(
        moved,
        "the reply moved the posterior (the check could tell)"
    );
}
