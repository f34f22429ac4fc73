//! The experiments' charts, drawn with `plotters` to SVG and PNG.

use crate::experiments::{
    Experiment, Record, COMBINATION_PROBLEMS, HORIZON_PROBLEMS, HORIZON_VALUES,
};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp_figures::{caption_font, color, legend, save, Draw, Figure, FONT};
use std::path::Path;

use charts::{CombinationChart, HorizonChart, SamplingChart};

mod charts;

/// The charts of an experiment other than Figure 2.
pub fn draw(experiment: Experiment, dir: &Path, records: &[Record]) -> Result<Vec<Figure>> {
    Ok(match experiment {
        Experiment::Table1 => vec![table1_chart(dir, records)?],
        Experiment::UniformPrior => uniform_prior_charts(dir, records)?,
        Experiment::Horizon => vec![save(
            dir,
            "horizon",
            "RLSP score against Alice's assumed horizon",
            (1100, 700),
            &HorizonChart { records },
        )?],
        Experiment::Combination => vec![save(
            dir,
            "combination",
            "Additive versus Bayesian combination",
            (1800, 650),
            &CombinationChart { records },
        )?],
        Experiment::Sampling => vec![save(
            dir,
            "sampling",
            "MCMC posterior mean versus gradient RLSP, seeds 0-4",
            (1200, 650),
            &SamplingChart { records },
        )?],
        Experiment::HorizonChoice => horizon_choice_charts(dir, records)?,
        Experiment::Figure2 => Vec::new(),
    })
}

/// The horizon-choice experiment's two charts: the chosen horizons against
/// the true H_A, and the scores at each.
fn horizon_choice_charts(dir: &Path, records: &[Record]) -> Result<Vec<Figure>> {
    let pick =
        |m: &'static str, start: &'static str| move |r: &Record| r.method == m && r.start == start;
    let horizons = |keep: &dyn Fn(&Record) -> bool| -> Vec<f64> {
        rlsp::PROBLEM_NAMES
            .iter()
            .map(|p| {
                records
                    .iter()
                    .find(|r| r.problem == *p && keep(r))
                    .map_or(f64::NAN, |r| r.horizon as f64)
            })
            .collect()
    };
    let auto = "rlsp-auto-horizon";
    Ok(vec![
        save(
            dir,
            "horizon-choice",
            "Alice's horizon chosen by the Laplace evidence against the true H_A",
            (1200, 650),
            &Bars {
                title: "Alice's horizon: the true H_A and the one of largest Laplace evidence",
                categories: problem_categories(),
                x_desc: "problem",
                y_desc: "H_A (actions)",
                groups: vec![
                    ("true H_A".into(), horizons(&pick("rlsp", "known"))),
                    ("chosen, known s_-T".into(), horizons(&pick(auto, "known"))),
                    (
                        "chosen, uniform s_-T".into(),
                        horizons(&pick(auto, "uniform")),
                    ),
                ],
            },
        )?,
        save(
            dir,
            "horizon-choice-scores",
            "RLSP score at the true H_A and at the chosen horizon",
            (1200, 650),
            &Bars {
                title: "RLSP score at the true H_A and at the chosen horizon",
                categories: problem_categories(),
                x_desc: "problem",
                y_desc: SCORE_DESC,
                groups: [
                    ("true H_A, known s_-T", "rlsp", "known"),
                    ("chosen, known s_-T", auto, "known"),
                    ("true H_A, uniform s_-T", "rlsp", "uniform"),
                    ("chosen, uniform s_-T", auto, "uniform"),
                ]
                .map(|(label, m, s)| (label.to_string(), scores(records, pick(m, s))))
                .to_vec(),
            },
        )?,
    ])
}

/// Table 1 as grouped bars: each method's score on each problem.
fn table1_chart(dir: &Path, records: &[Record]) -> Result<Figure> {
    save(
        dir,
        "table1",
        "Table 1: score of each method on each problem",
        (1200, 650),
        &Bars {
            title: "Table 1: fraction of the true reward's return, per method",
            categories: problem_categories(),
            x_desc: "problem",
            y_desc: SCORE_DESC,
            groups: rlsp::evaluation::METHOD_NAMES
                .iter()
                .filter(|&&m| records.iter().any(|r| r.method == m))
                .map(|&m| (format!("pi_{m}"), scores(records, |r| r.method == m)))
                .collect(),
        },
    )
}

/// The uniform-prior experiment's two charts: the scores, and the weights
/// of theta_Alice that Section 5.3 discusses.
fn uniform_prior_charts(dir: &Path, records: &[Record]) -> Result<Vec<Figure>> {
    Ok(vec![
        save(
            dir,
            "uniform-prior",
            "RLSP with known s_{-T} versus a uniform prior over s_{-T}: scores",
            (1200, 650),
            &Bars {
                title: "RLSP score: known s_-T versus a uniform prior over s_-T",
                categories: problem_categories(),
                x_desc: "problem",
                y_desc: SCORE_DESC,
                groups: ["known", "uniform"]
                    .map(|s| (format!("{s} s_-T"), scores(records, |r| r.start == s)))
                    .to_vec(),
            },
        )?,
        save(
            dir,
            "uniform-prior-theta",
            "RLSP with known s_{-T} versus a uniform prior over s_{-T}: the weights Section 5.3 discusses",
            (1200, 650),
            &Bars {
                title: "Inferred theta_Alice: known s_-T versus a uniform prior",
                categories: UNIFORM_PRIOR_WEIGHTS.iter().map(|w| w.0.to_string()).collect(),
                x_desc: "problem: feature",
                y_desc: "weight in theta_Alice",
                groups: ["known", "uniform"]
                    .map(|s| (format!("{s} s_-T"), uniform_prior_weights(records, s)))
                    .to_vec(),
            },
        )?,
    ])
}

/// The `UNIFORM_PRIOR_WEIGHTS` components of theta_Alice for one start
/// (NaN where a run is missing, so its bar is left out).
fn uniform_prior_weights(records: &[Record], start: &str) -> Vec<f64> {
    UNIFORM_PRIOR_WEIGHTS
        .iter()
        .map(|&(_, p, i)| {
            records
                .iter()
                .find(|r| r.problem == p && r.start == start)
                .and_then(|r| r.theta_alice.get(i).copied())
                .unwrap_or(f64::NAN)
        })
        .collect()
}

const SCORE_DESC: &str = "score (1 = as good as knowing the true reward)";

/// Short axis labels for the six problems.
pub fn short_name(problem: &str) -> &'static str {
    match problem {
        "room/default" => "room",
        "train/default" => "train",
        "apples/default" => "apples",
        "batteries/easy" => "batteries easy",
        "batteries/hard" => "batteries hard",
        "room/far-vase" => "far-away vase",
        _ => "?",
    }
}

/// Scores of the records that `keep` selects, one per problem in
/// `PROBLEM_NAMES` order (NaN where absent).
fn scores(records: &[Record], keep: impl Fn(&Record) -> bool) -> Vec<f64> {
    rlsp::PROBLEM_NAMES
        .iter()
        .map(|p| {
            records
                .iter()
                .find(|r| r.problem == *p && r.robot_temperature == 0.0 && keep(r))
                .map_or(f64::NAN, |r| r.score)
        })
        .collect()
}

/// Range of a set of scores, padded, always containing [0, 1].
fn score_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((0.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    (lo - 0.05 * (hi - lo)).min(0.0)..hi + 0.08 * (hi - lo)
}

/// Grouped bars: for each problem, one bar per group.
struct Bars {
    title: &'static str,
    /// Axis labels, one per category (the six problems unless given).
    categories: Vec<String>,
    x_desc: &'static str,
    y_desc: &'static str,
    groups: Vec<(String, Vec<f64>)>,
}

fn problem_categories() -> Vec<String> {
    rlsp::PROBLEM_NAMES
        .iter()
        .map(|p| short_name(p).to_string())
        .collect()
}

/// The theta_Alice components Section 5.3 talks about: (label, problem,
/// feature index).
const UNIFORM_PRIOR_WEIGHTS: [(&str, &str, usize); 8] = [
    ("room: vase", "room/default", 0),
    ("room: carpet", "room/default", 1),
    ("train: vase", "train/default", 0),
    ("train: train", "train/default", 2),
    ("apples: basket", "apples/default", 0),
    ("batt.: battery", "batteries/hard", 0),
    ("batt.: dead", "batteries/hard", 1),
    ("far: vase", "room/far-vase", 0),
];

impl Draw for Bars {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        // Head room above the bars for the legend.
        let values = self.groups.iter().flat_map(|g| g.1.iter().copied());
        let (lo, hi) = values
            .filter(|v| v.is_finite())
            .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        // Head room above the bars for the legend.
        let span = (hi - lo).max(1e-9);
        let y = (lo - 0.08 * span)..(hi + 0.4 * span);
        let k = self.categories.len();
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, caption_font())
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5f64..(k as f64 - 0.5), y)?;
        let label = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < k {
                self.categories[i as usize].clone()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(k + 1)
            .x_label_formatter(&label)
            .y_desc(self.y_desc)
            .x_desc(self.x_desc)
            .axis_desc_style((FONT, 20))
            .label_style((FONT, 18))
            .draw()?;
        let n = self.groups.len() as f64;
        let width = 0.8 / n;
        // Whole numbers (horizons) are labelled as such, others to 0.01.
        let whole = self
            .groups
            .iter()
            .flat_map(|g| g.1.iter())
            .all(|v| !v.is_finite() || v.fract() == 0.0);
        let decimals = if whole { 0 } else { 2 };
        for (g, (name, values)) in self.groups.iter().enumerate() {
            let c = color(g);
            let x0 = -0.4 + g as f64 * width;
            chart
                .draw_series(
                    values
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| v.is_finite())
                        .map(|(i, &v)| {
                            let x = i as f64 + x0;
                            Rectangle::new([(x, 0.0), (x + width * 0.92, v)], c.filled())
                        }),
                )?
                .label(name.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 7), (x + 16, y + 7)], c.filled()));
            chart.draw_series(
                values
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.is_finite())
                    .map(|(i, &v)| {
                        Text::new(
                            format!("{v:.decimals$}"),
                            (i as f64 + x0 + 0.01, v + 0.035),
                            (FONT, 13).into_font(),
                        )
                    }),
            )?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, 18)?;
        Ok(())
    }
}
