//! `rlsp explain --out DIR`: where Alice probably was (agent-position
//! occupancy over her past as a heatmap, s_0's objects drawn, the most
//! likely path over it) and the evidence curve over her horizon.

use crate::world::draw_object;
use crate::{register_fonts, save, Draw, Figure, FONT};
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rlsp::envs::{Cell, Floor, Scene};
use rlsp::Problem;
use std::path::Path;

/// Side of the heatmap panel, in pixels.
const MAP: i32 = 520;
const PATH: RGBColor = RGBColor(120, 40, 160);

/// What the figure shows.
pub struct Explanation<'a> {
    /// The problem explained.
    pub problem: &'a Problem,
    /// p(s_t = s | s_0) on the states the past can occupy.
    pub marginals: &'a rlsp::inference::Marginals,
    /// The most likely past's states.
    pub past: &'a [usize],
    /// ln p(s_0 | theta, H) for H = 0..=M.
    pub evidence: &'a [f64],
    /// The horizon the explanation used.
    pub horizon: usize,
}

struct Picture {
    scene: Scene,
    /// Expected number of past steps the agent spent in each cell, `[y, x]`.
    occupancy: Vec<f64>,
    path: Vec<Cell>,
    evidence: Vec<(usize, f64)>,
    horizon: usize,
    title: String,
}

/// Writes `explain.svg` and `explain.png` under `dir`.
///
/// # Errors
/// A world without pictures (a user's MDP), no font, unwritable files.
pub fn write(dir: &Path, e: &Explanation<'_>) -> Result<Figure> {
    let p = e.problem;
    let scene_of = |s: usize| {
        p.world
            .scene(s)
            .with_context(|| format!("--out draws the grid, and {} has no pictures", p.name))
    };
    let scene = scene_of(p.observed_state)?;
    let m = &e.marginals;
    let mut occupancy = vec![0.0; scene.width * scene.height];
    for (j, &s) in m.states.iter().enumerate() {
        let q: f64 = m.probabilities[j..].iter().step_by(m.states.len()).sum();
        if q > 0.0 {
            let agent = scene_of(s)?.agent;
            occupancy[agent.y * scene.width + agent.x] += q;
        }
    }
    let path = e
        .past
        .iter()
        .map(|&s| Ok(scene_of(s)?.agent))
        .collect::<Result<Vec<_>>>()?;
    let evidence = e
        .evidence
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .map(|(k, &v)| (k, v))
        .collect();
    register_fonts()?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let picture = Picture {
        scene,
        occupancy,
        path,
        evidence,
        horizon: e.horizon,
        title: format!(
            "{}: where Alice probably was over her {} steps, and the evidence for each horizon",
            p.name, e.horizon
        ),
    };
    save(
        dir,
        "explain",
        &picture.title.clone(),
        (2 * MAP as u32 + 160, MAP as u32 + 120),
        &picture,
    )
}

impl Draw for Picture {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.draw(&Text::new(
            self.title.as_str(),
            (20, 12),
            (FONT, 20).into_font().style(FontStyle::Bold),
        ))?;
        let (left, right) = root.split_horizontally(MAP + 60);
        self.draw_map(&left)?;
        self.draw_evidence(&right.margin(50, 20, 10, 20))
    }
}

impl Picture {
    fn draw_map<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let s = &self.scene;
        let cell = (MAP / s.width.max(s.height) as i32).max(2);
        let origin = (30, 60);
        let max = self
            .occupancy
            .iter()
            .copied()
            .fold(0.0, f64::max)
            .max(1e-300);
        let centre = |c: Cell| {
            (
                origin.0 + c.x as i32 * cell + cell / 2,
                origin.1 + c.y as i32 * cell + cell / 2,
            )
        };
        for y in 0..s.height {
            for x in 0..s.width {
                let c = Cell::new(x, y);
                let heat = self.occupancy[y * s.width + x] / max;
                // White (never there) to orange (most time spent there).
                let colour = RGBColor(
                    255,
                    (255.0 - 140.0 * heat) as u8,
                    (255.0 - 230.0 * heat) as u8,
                );
                let (px, py) = (origin.0 + x as i32 * cell, origin.1 + y as i32 * cell);
                area.draw(&Rectangle::new(
                    [(px, py), (px + cell, py + cell)],
                    colour.filled(),
                ))?;
                if cell >= 12 {
                    area.draw(&Rectangle::new(
                        [(px, py), (px + cell, py + cell)],
                        BLACK.mix(0.4),
                    ))?;
                }
                let goal = s.floor.iter().any(|&(fc, f)| fc == c && f == Floor::Goal);
                if goal && cell >= 20 {
                    area.draw(&Text::new("goal", (px + 3, py + 2), (FONT, 11)))?;
                }
            }
        }
        // Objects as s_0 holds them, where cells are large enough to show
        // them.
        if cell >= 40 {
            for &(c, object) in &s.objects {
                if !matches!(object, rlsp::envs::Object::Agent { .. }) {
                    draw_object(area, centre(c), object)?;
                }
            }
        }
        let points: Vec<(i32, i32)> = self.path.iter().map(|&c| centre(c)).collect();
        area.draw(&PathElement::new(points.clone(), PATH.stroke_width(4)))?;
        for &p in &points {
            area.draw(&Circle::new(p, 4, PATH.filled()))?;
        }
        if let (Some(&first), Some(&last)) = (points.first(), points.last()) {
            area.draw(&Circle::new(first, 9, PATH.stroke_width(3)))?;
            area.draw(&Rectangle::new(
                [(last.0 - 8, last.1 - 8), (last.0 + 8, last.1 + 8)],
                PATH.stroke_width(3),
            ))?;
        }
        let below = origin.1 + s.height as i32 * cell + 12;
        area.draw(&Text::new(
            "shade: expected steps the agent spent in each cell; line: the most likely past (circle: start, square: s_0)",
            (origin.0, below),
            (FONT, 13),
        ))?;
        Ok(())
    }

    fn draw_evidence<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (lo, hi) = self
            .evidence
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(_, v)| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if lo.is_finite() {
            // A band above the curve's highest point holds the label of
            // the horizon used, so the label never crosses the curve.
            (lo - 0.5, hi + 0.5 + 0.15 * (hi - lo + 1.0))
        } else {
            (-1.0, 0.0)
        };
        let max_h = self.evidence.last().map_or(1, |&(k, _)| k).max(1) as f64;
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..max_h + 0.5, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("Alice's horizon H (actions)")
            .y_desc("log p(s_0 | theta, H)")
            .axis_desc_style((FONT, 16))
            .label_style((FONT, 14))
            .draw()?;
        let points: Vec<(f64, f64)> = self.evidence.iter().map(|&(k, v)| (k as f64, v)).collect();
        chart.draw_series(LineSeries::new(points.clone(), PATH.stroke_width(3)))?;
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, PATH.filled())))?;
        if let Some(&(k, v)) = self.evidence.iter().find(|&&(k, _)| k == self.horizon) {
            chart.draw_series(std::iter::once(Circle::new(
                (k as f64, v),
                9,
                RED.stroke_width(3),
            )))?;
            // A dashed marker from the point to the band at the top, and the
            // label there, on the side with more room.
            chart.draw_series(DashedLineSeries::new(
                [(k as f64, v), (k as f64, hi)],
                6,
                4,
                RED.stroke_width(1),
            ))?;
            let side = if (k as f64) < max_h / 2.0 {
                HPos::Left
            } else {
                HPos::Right
            };
            let style = (FONT, 14)
                .into_font()
                .color(&RED)
                .pos(Pos::new(side, VPos::Top));
            chart.draw_series(std::iter::once(Text::new(
                format!(" H used = {k} "),
                (k as f64, hi),
                style,
            )))?;
        }
        Ok(())
    }
}
