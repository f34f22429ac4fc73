//! `rlsp conflicts --out DIR`: each feature's marginal posterior density of
//! theta_Alice (a histogram of the draws) with theta_spec and 0 marked,
//! titled with its verdict.

use crate::{register_fonts, save, Draw, Figure, FONT};
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp::evaluation::ConflictReport;
use std::path::Path;

/// Panels per row, and each panel's size in pixels.
const COLUMNS: usize = 4;
const PANEL: (u32, u32) = (340, 220);
/// Histogram bins per panel.
const BINS: usize = 40;
const DENSITY: RGBColor = RGBColor(40, 90, 170);

struct Picture<'a> {
    report: &'a ConflictReport,
    /// Each feature's draws.
    columns: Vec<Vec<f64>>,
    title: String,
}

/// Writes `conflicts.svg` and `conflicts.png` under `dir`.
///
/// # Errors
/// No font, unwritable files.
pub fn write(dir: &Path, problem: &str, report: &ConflictReport, draws: &[f64]) -> Result<Figure> {
    let d = report.features.len();
    let columns = (0..d)
        .map(|f| draws.iter().skip(f).step_by(d).copied().collect())
        .collect();
    register_fonts()?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let picture = Picture {
        report,
        columns,
        title: format!(
            "{problem}: posterior of theta_Alice per feature (red: theta_spec, grey: 0; {:.0}% verdicts)",
            100.0 * report.confidence
        ),
    };
    let rows = d.div_ceil(COLUMNS) as u32;
    let size = (PANEL.0 * COLUMNS as u32, PANEL.1 * rows + 50);
    save(dir, "conflicts", &picture.title.clone(), size, &picture)
}

impl Draw for Picture<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.draw(&Text::new(
            self.title.as_str(),
            (16, 12),
            (FONT, 18).into_font().style(FontStyle::Bold),
        ))?;
        let body = root.margin(45, 0, 0, 0);
        let rows = self.columns.len().div_ceil(COLUMNS);
        let panels = body.split_evenly((rows, COLUMNS));
        for (f, area) in panels.iter().enumerate().take(self.columns.len()) {
            self.panel(area, f)?;
        }
        Ok(())
    }
}

impl Picture<'_> {
    fn panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, f: usize) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let row = &self.report.features[f];
        let x = &self.columns[f];
        let lo = x.iter().copied().fold(row.theta_spec.min(0.0), f64::min);
        let hi = x.iter().copied().fold(row.theta_spec.max(0.0), f64::max);
        let pad = 0.05 * (hi - lo).max(1e-6);
        let (lo, hi) = (lo - pad, hi + pad);
        let width = (hi - lo) / BINS as f64;
        let mut counts = vec![0usize; BINS];
        for v in x {
            let b = (((v - lo) / width) as usize).min(BINS - 1);
            counts[b] += 1;
        }
        // Counts to a density: its area is 1.
        let scale = 1.0 / (x.len() as f64 * width);
        let top = counts.iter().copied().max().unwrap_or(1) as f64 * scale * 1.1;
        let mut chart = ChartBuilder::on(&area.margin(8, 8, 8, 8))
            .caption(
                format!("{}: {}", row.feature, row.verdict.name()),
                (FONT, 14),
            )
            .x_label_area_size(24)
            .y_label_area_size(36)
            .build_cartesian_2d(lo..hi, 0.0..top.max(1e-9))?;
        chart
            .configure_mesh()
            .label_style((FONT, 11))
            .disable_mesh()
            .draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(b, &c)| {
            let x0 = lo + b as f64 * width;
            Rectangle::new(
                [(x0, 0.0), (x0 + width, c as f64 * scale)],
                DENSITY.mix(0.6).filled(),
            )
        }))?;
        for (at, colour) in [(0.0, BLACK.mix(0.4)), (row.theta_spec, RED.mix(0.9))] {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(at, 0.0), (at, top)],
                colour.stroke_width(2),
            )))?;
        }
        Ok(())
    }
}
