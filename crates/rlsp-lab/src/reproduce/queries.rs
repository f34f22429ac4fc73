//! `rlsp reproduce queries`: the robot's score after 0 to 5 simulated
//! answers per acquisition rule on the six problems and the shipped
//! conflict problem, and the cautious robot's without a question
//! (`crate::experiments::questions`); a CSV, a figure of regret against the
//! number of questions, and a report.

use super::report::IndexRow;
use crate::experiments::questions::{
    run_problem, summarize, ProblemRecord, QuerySummary, ANSWER_SEEDS, EXPERIMENT_RISK,
};
use crate::experiments::Scale;
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp::options::Choice;
use rlsp::queries::Acquisition;
use rlsp::Problem;
use rlsp_figures::{caption_font, color, save, Draw, FONT};
use std::fmt::Write as _;
use std::path::Path;

/// The shipped problem file where RLSP's conflict shows (one vase on
/// Alice's path, one off it), beside the six.
const TWO_VASES: &str = include_str!("../../../../problems/two-vases.toml");

/// The experiment's problems: the six, then the conflict problem.
fn problems() -> Result<Vec<Problem>> {
    let mut out: Vec<Problem> = rlsp::PROBLEM_NAMES
        .iter()
        .map(|n| Problem::by_name(n))
        .collect::<rlsp::Result<_>>()?;
    let file = rlsp::problem_file::parse("problems/two-vases.toml", TWO_VASES)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    out.push(file.problem);
    Ok(out)
}

/// Runs the experiment into `dir`: its line of the index.
pub fn run(dir: &Path, scale: Scale, quiet: bool) -> Result<IndexRow> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let start = std::time::Instant::now();
    let problems = problems()?;
    let task = rlsp::progress::Task::start("queries: problems", problems.len() as u64);
    let mut records = Vec::new();
    for p in &problems {
        records.push(run_problem(p, scale).with_context(|| format!("queries on {}", p.name))?);
        task.advance(1);
    }
    drop(task);
    let summary = summarize(&records);
    let rows = write_csv(dir, &records)?;
    rlsp_figures::register_fonts()?;
    let figure = save(
        dir,
        "queries",
        "Mean regret against the number of questions",
        (1000, 640),
        &RegretChart { summary: &summary },
    )?;
    let seconds = start.elapsed().as_secs_f64();
    super::report::finish(
        dir,
        (
            "queries",
            "Beyond the paper: asking Alice, and the cautious robot (Section 6 and Appendix C's remedies)",
        ),
        (rows, seconds),
        report(&records, &summary, &figure.png, seconds, scale),
        quiet,
    )
}

/// One row per session and number of questions.
fn write_csv(dir: &Path, records: &[ProblemRecord]) -> Result<usize> {
    let mut text = String::from("problem,acquisition,seed,questions,score,ease,kind,reruns\n");
    let mut rows = 0;
    for r in records {
        for s in &r.sessions {
            for k in 0..s.scores.len() {
                let (ease, kind) = match k {
                    0 => (String::new(), ""),
                    _ => (format!("{:.6}", s.ease[k - 1]), s.kinds[k - 1]),
                };
                writeln!(
                    text,
                    "{},{},{},{k},{:.6},{ease},{kind},{}",
                    r.problem,
                    s.acquisition.name(),
                    s.seed,
                    s.scores[k],
                    s.reruns
                )?;
                rows += 1;
            }
        }
    }
    let mut cautious = String::from("problem,mean_score,cautious_score\n");
    for r in records {
        writeln!(
            cautious,
            "{},{:.6},{:.6}",
            r.problem, r.mean_score, r.cautious_score
        )?;
    }
    std::fs::write(dir.join("queries.csv"), text).context("writing queries.csv")?;
    std::fs::write(dir.join("cautious.csv"), cautious).context("writing cautious.csv")?;
    Ok(rows)
}

struct RegretChart<'a> {
    summary: &'a QuerySummary,
}

impl Draw for RegretChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let s = self.summary;
        let top = s
            .mean_regret
            .iter()
            .flat_map(|(_, r)| r.iter().copied())
            .chain([s.cautious_regret])
            .fold(0.01f64, f64::max);
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Mean regret (1 - score) over the problems and answer seeds",
                caption_font(),
            )
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.2f64..s.rounds as f64 + 0.2, 0f64..top * 1.15)?;
        chart
            .configure_mesh()
            .x_desc("questions asked")
            .y_desc("mean regret")
            .axis_desc_style((FONT, 20))
            .label_style((FONT, 18))
            .draw()?;
        for (i, (a, regret)) in s.mean_regret.iter().enumerate() {
            let c = color(i);
            let points: Vec<(f64, f64)> = regret
                .iter()
                .enumerate()
                .map(|(k, &r)| (k as f64, r))
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), c.stroke_width(3)))?
                .label(a.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, c.filled())))?;
        }
        let c = color(6);
        chart
            .draw_series(LineSeries::new(
                vec![
                    (0.0, s.cautious_regret),
                    (s.rounds as f64, s.cautious_regret),
                ],
                c.stroke_width(2),
            ))?
            .label(format!(
                "cautious ({}), no question",
                EXPERIMENT_RISK.name()
            ))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
        rlsp_figures::legend(&mut chart, SeriesLabelPosition::UpperRight, 18)?;
        Ok(())
    }
}

fn report(
    records: &[ProblemRecord],
    s: &QuerySummary,
    png: &str,
    seconds: f64,
    scale: Scale,
) -> String {
    let mut md = String::from("# Asking Alice, and the cautious robot\n\n");
    if scale == Scale::Smoke {
        md.push_str("**Smoke scale: short chains, one seed, two questions. Not results.**\n\n");
    }
    let _ = writeln!(
        md,
        "Command: `rlsp reproduce queries` ({seconds:.0} s). Each problem's posterior is read by NUTS \
         (4 chains of 500 draws after 500 of warm-up); the robot then asks up to {} questions, each \
         chosen by the rule among the comparisons of its plans for the posterior mean and 20 \
         posterior draws, and one sign question per feature. theta_true answers by the answer model \
         (comparisons: P(A) = sigmoid((R(A) - R(B)) / 1), R summed over the robot's 20 states; feature \
         questions: the sign beyond a margin of 0.1, noise rate 0.1), seeds {:?} (the seeds vary the \
         answers and the random rule's draws: every session starts from the same posterior draws, \
         NUTS seed 0). After each answer the \
         draws are reweighted, or NUTS runs again on the posterior with every answer when their \
         effective sample size falls below a quarter of the draws. The score is the plan for the \
         posterior mean, measured with theta_true. The cautious robot chooses, with no question, among \
         the plans for the mean and for 20 draws the one with the best {} of its return over the draws.\n",
        s.rounds,
        &ANSWER_SEEDS[..records.first().map_or(0, |r| r.sessions.len() / Acquisition::VALUES.len())],
        EXPERIMENT_RISK.name()
    );
    let reruns: usize = records
        .iter()
        .flat_map(|r| &r.sessions)
        .map(|s| s.reruns)
        .sum();
    let reused: usize = records.iter().map(|r| r.reused_runs).sum();
    let _ = writeln!(
        md,
        "The sessions needed NUTS again {reruns} times in all; {reused} of those took the draws \
         another session of the same problem had run (or was running) for the same answers so far \
         (the same draws a new run gives), so NUTS ran again {} times, once for each distinct set of \
         answers.\n",
        reruns.saturating_sub(reused)
    );
    let _ = writeln!(md, "![regret]({png})\n");
    md.push_str("## Mean regret over the problems\n\n| rule |");
    for k in 0..=s.rounds {
        let _ = write!(md, " {k} |");
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(s.rounds + 1));
    md.push('\n');
    for (a, regret) in &s.mean_regret {
        let _ = write!(md, "| {} |", a.name());
        for r in regret {
            let _ = write!(md, " {r:.4} |");
        }
        md.push('\n');
    }
    let _ = writeln!(
        md,
        "| cautious ({}), no question | {:.4} |\n",
        EXPERIMENT_RISK.name(),
        s.cautious_regret
    );
    md.push_str("## Per problem: mean score after k questions\n\n| problem | no question | cautious | rule |");
    for k in 1..=s.rounds {
        let _ = write!(md, " {k} |");
    }
    md.push_str("\n|---|---|---|---|");
    md.push_str(&"---|".repeat(s.rounds));
    md.push('\n');
    for r in records {
        for (p, a, scores) in s.scores.iter().filter(|(p, _, _)| *p == r.problem) {
            let _ = write!(
                md,
                "| {p} | {:.3} | {:.3} | {} |",
                r.mean_score,
                r.cautious_score,
                a.name()
            );
            for x in &scores[1..] {
                let _ = write!(md, " {x:.3} |");
            }
            md.push('\n');
        }
    }
    md.push_str("\n## How easy the questions are\n\ntheta_true's probability of its likeliest reply, averaged over the questions each rule asked (1 is a question the person answers without hesitation; 0.5 a coin flip between two outcomes), and the share of feature questions.\n\n| rule | ease | feature questions |\n|---|---|---|\n");
    for (a, ease, features) in &s.ease {
        let _ = writeln!(
            md,
            "| {} | {ease:.3} | {:.0}% |",
            a.name(),
            100.0 * features
        );
    }
    md.push_str("\n## What the runs show\n\n");
    let regret = |a: Acquisition, k: usize| {
        s.mean_regret
            .iter()
            .find(|(b, _)| *b == a)
            .map_or(f64::NAN, |(_, r)| r[k.min(s.rounds)])
    };
    for k in 1..=3.min(s.rounds) {
        let (e, r) = (regret(Acquisition::Evoi, k), regret(Acquisition::Random, k));
        let _ = writeln!(
            md,
            "- After {k} question(s): EVOI's mean regret {e:.4}, random's {r:.4}: EVOI {}.",
            if e < r - 1e-12 {
                "is lower"
            } else if e > r + 1e-12 {
                "is higher"
            } else {
                "ties"
            }
        );
    }
    if let Some(far) = records.iter().find(|r| r.problem == "room/far-vase") {
        let after = |a: Acquisition, k: usize| {
            s.scores
                .iter()
                .find(|(p, b, _)| *p == far.problem && *b == a)
                .map_or(f64::NAN, |(_, _, x)| x[k.min(s.rounds)])
        };
        let _ = writeln!(
            md,
            "- room/far-vase: {:.3} without a question; the cautious robot {:.3}; after one EVOI question {:.3}, after two {:.3} (information gain after one: {:.3}).",
            far.mean_score,
            far.cautious_score,
            after(Acquisition::Evoi, 1),
            after(Acquisition::Evoi, 2),
            after(Acquisition::Information, 1),
        );
    }
    if s.lowered.is_empty() {
        md.push_str("- Where RLSP already succeeds (score at least 0.95 with no question), no rule's mean score after any number of questions is below its no-question score.\n");
    } else {
        md.push_str("- Where RLSP already succeeds (score at least 0.95 with no question), the mean score fell below the no-question score for:");
        for (p, a, k) in &s.lowered {
            let _ = write!(md, " {p} {} after {k};", a.name());
        }
        md.push_str(" (answers are noisy: a single seed's answer can move the posterior's mean plan away from the best one).\n");
    }
    md
}
