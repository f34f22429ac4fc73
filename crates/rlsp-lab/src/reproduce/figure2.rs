//! Figure 2: for each problem, s_{-T}, s_0 and the robot's 20-state
//! trajectories under pi_spec and pi_RLSP, drawn on the grid.

use super::plots::short_name;
use crate::experiments::Record;
use anyhow::{bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp::envs::Scene;
use rlsp::Problem;
use rlsp_figures::world::{draw_legend, draw_panel, Panel, PANEL_H, PANEL_W, RLSP_PATH, SPEC_PATH};
use rlsp_figures::{save, Draw, Figure, FONT};
use std::collections::HashMap;
use std::path::Path;

/// Width of the problem-name column.
const LABEL_W: i32 = 170;
const HEADER_H: i32 = 50;
const LEGEND_H: i32 = 110;

/// The drawable form of state `s` of `problem`, as its environment
/// describes it.
fn scene(problem: &Problem, s: usize) -> Result<Scene> {
    problem
        .world
        .scene(s)
        .with_context(|| format!("figure 2 cannot draw the world of {}", problem.name))
}

struct Figure2 {
    rows: Vec<(String, Vec<Panel>)>,
}

/// Draws Figure 2 from the figure2 experiment's records.
pub fn draw(
    dir: &Path,
    records: &[Record],
    problems: &HashMap<&'static str, Problem>,
) -> Result<Figure> {
    let mut rows = Vec::new();
    for name in rlsp::PROBLEM_NAMES {
        let problem = &problems[name];
        let mut panels = vec![
            Panel {
                title: "s_-T (Alice's start)".into(),
                scene: scene(
                    problem,
                    problem
                        .initial_state()
                        .context("Figure 2 draws a known s_-T")?,
                )?,
                path: None,
            },
            Panel {
                title: "s_0 (observed)".into(),
                scene: scene(problem, problem.observed_state)?,
                path: None,
            },
        ];
        for (method, label, colour) in [
            ("spec", "pi_spec", SPEC_PATH),
            ("rlsp", "pi_RLSP", RLSP_PATH),
        ] {
            let Some(r) = records
                .iter()
                .find(|r| r.problem == name && r.method == method)
            else {
                bail!("figure2: no {method} record for {name}");
            };
            let Some(&last) = r.trajectory.last() else {
                bail!("figure2: the {method} record for {name} has no trajectory");
            };
            let path = r
                .trajectory
                .iter()
                .map(|&s| Ok(scene(problem, s)?.agent))
                .collect::<Result<Vec<_>>>()?;
            panels.push(Panel {
                title: format!("{label}: score {:.3}", r.score),
                scene: scene(problem, last)?,
                path: Some((path, colour)),
            });
        }
        rows.push((name.to_string(), panels));
    }
    let width = (LABEL_W + 4 * PANEL_W + 20) as u32;
    let height = (HEADER_H + 6 * PANEL_H + LEGEND_H) as u32;
    save(
        dir,
        "figure2",
        "Figure 2: s_-T, s_0 and the robot's trajectories under pi_spec and pi_RLSP",
        (width, height),
        &Figure2 { rows },
    )
}

impl Draw for Figure2 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let title = (FONT, 26).into_font().style(FontStyle::Bold);
        root.draw(&Text::new(
            "Figure 2: Alice's start s_-T, the observed s_0, and the robot's 20 states under pi_spec and pi_RLSP",
            (20, 12),
            title,
        ))?;
        for (row, (name, panels)) in self.rows.iter().enumerate() {
            let y0 = HEADER_H + row as i32 * PANEL_H;
            root.draw(&Text::new(
                short_name(name),
                (12, y0 + PANEL_H / 2 - 20),
                (FONT, 22).into_font().style(FontStyle::Bold),
            ))?;
            root.draw(&Text::new(
                name.as_str(),
                (12, y0 + PANEL_H / 2 + 8),
                (FONT, 15),
            ))?;
            for (col, panel) in panels.iter().enumerate() {
                let x0 = LABEL_W + col as i32 * PANEL_W;
                draw_panel(root, panel, (x0, y0))?;
            }
        }
        draw_legend(root, HEADER_H + 6 * PANEL_H + 10)
    }
}
