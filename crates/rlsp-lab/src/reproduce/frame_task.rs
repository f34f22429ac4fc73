//! `rlsp reproduce frame-task`: on the shipped problems of several
//! observations, the robot's score with theta_spec, the paper's additive
//! combination on its own observation, every observation pooled, and the
//! frame combination; theta_frame against the truth; the consistency of
//! theta_frame as people are added (`crate::experiments::frame_task`).

use super::report::IndexRow;
use crate::experiments::frame_task::{
    consistency, consistency_seeds, frame_task_row, mean_errors, ConsistencyRow, FrameTaskRow,
    CONSISTENCY_PEOPLE, FRAME_TASK_FILES,
};
use crate::experiments::Scale;
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp_figures::{caption_font, color, save, Draw, FONT};
use std::fmt::Write as _;
use std::path::Path;

/// Runs the experiment into `dir`: its line of the index.
pub fn run(dir: &Path, scale: Scale, quiet: bool) -> Result<IndexRow> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let start = std::time::Instant::now();
    let mut rows = Vec::new();
    for (path, text) in FRAME_TASK_FILES {
        let file = rlsp::problem_file::parse(path, text).map_err(|e| anyhow::anyhow!("{e}"))?;
        let jp = file
            .joint
            .context("a shipped file of several observations")?;
        rows.push(frame_task_row(&jp, scale).with_context(|| format!("frame-task on {path}"))?);
    }
    let cells = consistency(&CONSISTENCY_PEOPLE, scale)?;
    let mut csv = String::from(
        "problem,observations,spec,additive_one,additive_pooled,frame,frame_error,converged\n",
    );
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{}",
            r.problem,
            r.observations,
            r.spec,
            r.additive_one,
            r.additive_pooled,
            r.frame,
            r.frame_error(),
            r.converged
        );
    }
    std::fs::write(dir.join("frame_task.csv"), csv).context("writing frame_task.csv")?;
    let mut csv = String::from("people,seed,frame_error,converged\n");
    for c in &cells {
        let _ = writeln!(
            csv,
            "{},{},{:.6},{}",
            c.people, c.seed, c.error, c.converged
        );
    }
    std::fs::write(dir.join("consistency.csv"), csv).context("writing consistency.csv")?;
    rlsp_figures::register_fonts()?;
    let figure = save(
        dir,
        "consistency",
        "theta_frame's error against the number of people",
        (900, 600),
        &ErrorChart { cells: &cells },
    )?;
    let seconds = start.elapsed().as_secs_f64();
    super::report::finish(
        dir,
        (
            "frame-task",
            "Beyond the paper: several observations, the frame apart from the tasks (Section 7's proposed remedy)",
        ),
        (rows.len() + cells.len(), seconds),
        report(&rows, &cells, &figure.png, seconds, scale),
        quiet,
    )
}

struct ErrorChart<'a> {
    cells: &'a [ConsistencyRow],
}

impl Draw for ErrorChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let top = self.cells.iter().map(|c| c.error).fold(0.1f64, f64::max);
        let mut chart = ChartBuilder::on(root)
            .caption(
                "||theta_frame - truth|| by number of people (log2)",
                caption_font(),
            )
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.3f64..4.3, 0f64..top * 1.1)?;
        chart
            .configure_mesh()
            .x_desc("log2 of the number of people")
            .y_desc("error of theta_frame")
            .axis_desc_style((FONT, 20))
            .label_style((FONT, 18))
            .draw()?;
        let c = color(0);
        chart.draw_series(
            self.cells
                .iter()
                .map(|r| Circle::new(((r.people as f64).log2(), r.error), 4, c.mix(0.4).filled())),
        )?;
        let means: Vec<(f64, f64)> = mean_errors(self.cells)
            .into_iter()
            .map(|(k, e)| ((k as f64).log2(), e))
            .collect();
        chart.draw_series(LineSeries::new(means, color(1).stroke_width(3)))?;
        Ok(())
    }
}

fn report(
    rows: &[FrameTaskRow],
    cells: &[ConsistencyRow],
    png: &str,
    seconds: f64,
    scale: Scale,
) -> String {
    let mut md = String::from("# Several observations: the frame apart from the tasks\n\n");
    if scale == Scale::Smoke {
        md.push_str("**Smoke scale: one gradient step, two seeds. Not results.**\n\n");
    }
    let _ = writeln!(
        md,
        "Command: `rlsp reproduce frame-task` ({seconds:.0} s). Person k's reward is theta_frame + theta_task,k: \
         theta_frame under the paper's Gaussian prior (std 0.5), each task under a Laplace prior (scale 1), \
         the joint mode by proximal gradient ascent (at most 1000 steps, theta_frame's step divided by K). \
         The robot acts in the last observation's world; its true reward is theta_spec + the true frame.\n"
    );
    md.push_str("| problem | K | spec | additive, its own observation | additive, all pooled | frame | error of theta_frame | converged |\n|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
            r.problem,
            r.observations,
            r.spec,
            r.additive_one,
            r.additive_pooled,
            r.frame,
            r.frame_error(),
            r.converged
        );
    }
    md.push_str("\n## Does the decomposition remove the conflict?\n\n");
    for r in rows {
        let verdict = if r.frame + 1e-9 >= r.additive_one.max(r.additive_pooled) {
            if r.frame > 0.99 {
                "the frame combination scores as the true reward does: the decomposition removes the conflict"
            } else {
                "the frame combination does best of the three RLSP robots, but not as the true reward does: the frame keeps part of a person's task"
            }
        } else {
            "the frame combination does worse than an additive robot here"
        };
        let frame: Vec<String> = r
            .feature_names
            .iter()
            .zip(&r.theta_frame)
            .filter(|(_, v)| v.abs() >= 0.1)
            .map(|(n, v)| format!("{n} {v:.2}"))
            .collect();
        let _ = writeln!(
            md,
            "- **{}**: {verdict} (frame {:.3}, additive on its own observation {:.3}, pooled {:.3}). theta_frame's weights of at least 0.1: {}.",
            r.problem,
            r.frame,
            r.additive_one,
            r.additive_pooled,
            if frame.is_empty() { "none".into() } else { frame.join(", ") }
        );
    }
    let _ = writeln!(
        md,
        "\n## Consistency\n\nK people share the frame of room/two-doors (vases are bad); each has a random sparse task (one goal, weight +2 or -2) and is observed at the end of a trajectory drawn from Alice's own model. Error = ||theta_frame - truth||_2, mean over seeds {:?}.\n",
        consistency_seeds(scale)
    );
    md.push_str("| people | mean error | converged |\n|---|---|---|\n");
    for (k, e) in mean_errors(cells) {
        let of_k: Vec<_> = cells.iter().filter(|c| c.people == k).collect();
        let conv = of_k.iter().filter(|c| c.converged).count();
        let _ = writeln!(md, "| {k} | {e:.3} | {conv}/{} |", of_k.len());
    }
    let _ = writeln!(md, "\n![consistency]({png})");
    md
}
