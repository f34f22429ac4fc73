//! `rlsp ask`: the robot asks Alice the questions worth most, each answer
//! updating its posterior and its plan; answers simulated from theta_true
//! or typed at the terminal.

use super::infer::diverged;
use super::*;
use rlsp::options::AskOptions;
use rlsp::queries::{parse_reply, reply_help, Asking, Query, Round, SimulatedPerson};
use std::io::BufRead;

/// Who answers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AnswersArg {
    /// theta_true answers, by the answer model (seeded by --seed).
    Simulated,
    /// The person at the terminal (standard input).
    Interactive,
    /// People in a web browser (the page's URL is printed first).
    Browser,
}

/// The flags of `rlsp ask`, as typed.
pub struct AskArgs<'a> {
    /// `--queries`.
    pub queries: Option<&'a str>,
    /// `--acquisition`.
    pub acquisition: Option<rlsp::queries::Acquisition>,
    /// `--questions`.
    pub questions: Option<rlsp::queries::QuestionKinds>,
    /// `--candidates`.
    pub candidates: Option<&'a str>,
    /// `--answers`.
    pub answers: AnswersArg,
    /// `--risk`.
    pub risk: Option<&'a str>,
    /// `--inference`.
    pub inference: Option<rlsp::options::InferenceKind>,
    /// `--host`, `--port`, `--log`, `--resume`, `--sessions`.
    pub serve: super::ask_browser::ServeFlags<'a>,
}

/// `rlsp ask`
pub fn ask(arg: &ProblemArg, a: AskArgs<'_>, args: &InferArgs, json: bool) -> Result<()> {
    let count = |opt, v: Option<&str>| {
        v.map(|t| rlsp::options::schema::parse_count(opt, t))
            .transpose()
    };
    let mut rlsp_opts = crate::options::rlsp_options(args, a.inference, None)?;
    rlsp_opts.risk = a.risk.map(rlsp::evaluation::Risk::parse).transpose()?;
    let opts = AskOptions {
        queries: count(Opt::Queries, a.queries)?,
        acquisition: a.acquisition,
        questions: a.questions,
        candidates: count(Opt::Candidates, a.candidates)?,
        rlsp: rlsp_opts,
    };
    let p = &load(arg)?;
    let (params, ask_params, queries) = opts.resolve(p)?;
    let mut person = match a.answers {
        AnswersArg::Simulated => Some(SimulatedPerson::new(
            p.true_theta()
                .context("--answers simulated answers with theta_true; use --answers interactive")?
                .to_vec(),
            ask_params.model,
            ask_params.seed,
        )),
        AnswersArg::Interactive | AnswersArg::Browser => None,
    };
    let eval = EvaluationParams::default();
    if let Some(serve) = a.serve.options(a.answers)? {
        let first = || Asking::new(p, &params, &eval, ask_params);
        return super::ask_browser::serve(
            p,
            (queries, ask_params.seed),
            first,
            &serve,
            (json, args),
        );
    }
    let mut session = Asking::new(p, &params, &eval, ask_params).map_err(|e| diverged(e, args))?;
    if !json {
        println!(
            "{}: {queries} question(s), acquisition {}, answers {}; score before any: {}",
            p.name,
            rlsp::options::Choice::name(ask_params.acquisition),
            match a.answers {
                AnswersArg::Simulated => "simulated from theta_true",
                AnswersArg::Interactive => "typed",
                AnswersArg::Browser => "in the browser",
            },
            score_text(session.initial_score())
        );
    }
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let mut asked = 0;
    let ran = session.run(
        queries,
        |query| {
            asked += 1;
            match &mut person {
                Some(person) => Ok(person.reply(&query.question)),
                None => read_reply(p, query, asked - 1, &mut lines)
                    .map_err(|e| e.context(format!("question {asked}"))),
            }
        },
        |k, round| {
            if !json {
                print_round(k, round, a.answers == AnswersArg::Interactive);
            }
        },
    );
    let failure = match ran {
        Ok(false) if !json => {
            println!("no question left worth asking: the robot's plans agree");
            None
        }
        Ok(_) => None,
        Err(e) => Some(e),
    };
    let score = session.score().unwrap_or(None);
    if json {
        print_json(&session_json(p, &session, score, failure.as_ref()))?;
    } else if failure.is_none() {
        println!("final score: {}", score_text(score));
    }
    match failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

pub(super) fn score_text(score: Option<f64>) -> String {
    score.map_or("- (no theta_true)".to_string(), |s| format!("{s:.3}"))
}

/// Shows the question (both outcomes drawn, for a comparison) and reads
/// reply lines from standard input until one is a reply: a line that is
/// not says which replies are allowed and asks again, so that a slip
/// loses no answer given. Only the end of the input (or a read error)
/// ends the session.
fn read_reply(
    p: &Problem,
    query: &Query,
    k: usize,
    lines: &mut impl Iterator<Item = std::io::Result<String>>,
) -> Result<usize> {
    eprintln!("\nquestion {}: {}", k + 1, query.text);
    if let Some([a, b]) = &query.outcomes {
        let end = |o: &rlsp::evaluation::Outcome| *o.trajectory.last().expect("s_0 at least");
        let blocks = [
            format!("A (where the robot ends)\n{}", draw(p, end(a))),
            format!("B (where the robot ends)\n{}", draw(p, end(b))),
        ];
        eprint!("{}", side_by_side(&blocks, 2));
    }
    let replies = query.replies().join("/");
    loop {
        eprint!("your answer ({replies}): ");
        let next = lines.next();
        // Piped input is not echoed: end the prompt's line, so that what
        // follows (an error, the next question) starts its own.
        if !std::io::IsTerminal::is_terminal(&std::io::stdin()) {
            eprintln!();
        }
        let line = match next {
            Some(Ok(line)) => line,
            Some(Err(e)) => return Err(anyhow::Error::from(e).context("reading the answer")),
            None => bail!("the input ended before an answer ({replies})"),
        };
        match parse_reply(&query.question, &line) {
            Ok(reply) => return Ok(reply),
            Err(_) => {
                let got = match line.trim() {
                    "" => "an empty line".to_string(),
                    t => format!("\"{t}\""),
                };
                eprintln!(
                    "{got} is not an answer: type {}",
                    reply_help(&query.question)
                );
            }
        }
    }
}

/// Prints a round: the question (unless the person just read it at the
/// prompt and typed the answer), the answer, and what followed.
pub(super) fn print_round(k: usize, r: &Round, typed: bool) {
    if typed {
        println!(
            "\nquestion {}: answered {} (its predicted probability {:.2})",
            k + 1,
            r.answer(),
            r.probability
        );
    } else {
        println!(
            "\nquestion {}: {}\n  answer: {} (its predicted probability {:.2})",
            k + 1,
            r.query.text,
            r.answer(),
            r.probability
        );
    }
    let posterior: Vec<String> = r
        .posterior
        .iter()
        .map(|f| format!("{} {:+.2} ± {:.2}", f.feature, f.mean, f.std))
        .collect();
    println!(
        "  posterior of theta_Alice: {}\n  effective draws {:.0}{}; score now {}",
        posterior.join(", "),
        r.ess,
        if r.resampled {
            " (the inference ran again with every answer)"
        } else {
            ""
        },
        score_text(r.score)
    );
}

pub(super) fn session_json(
    p: &Problem,
    s: &Asking<'_>,
    score: Option<f64>,
    failure: Option<&anyhow::Error>,
) -> serde_json::Value {
    let names = p.mdp().feature_names();
    let rounds: Vec<serde_json::Value> = s
        .rounds()
        .iter()
        .map(|r| {
            json!({
                "question": r.query.text,
                "answer": r.answer(),
                "score": r.score,
                "kind": rlsp::queries::log::question_json(&r.query.question, names),
                "value": r.query.value,
                "probability": r.probability,
                "ess": r.ess,
                "resampled": r.resampled,
                "posterior": r.posterior.iter().map(|f| json!({
                    "feature": f.feature, "mean": f.mean, "std": f.std,
                })).collect::<Vec<_>>(),
                "trajectories": r.query.outcomes.as_ref().map(|o| json!([o[0].trajectory, o[1].trajectory])),
            })
        })
        .collect();
    json!({
        "problem": p.name,
        "acquisition": rlsp::options::Choice::name(s.params().acquisition),
        "questions": rlsp::options::Choice::name(s.params().questions),
        "initial_score": s.initial_score(),
        "rounds": rounds,
        "score": score,
        "feature_names": names,
        "error": failure.map(|e| e.chain().map(crate::options::message).collect::<Vec<_>>().join(": ")),
    })
}
