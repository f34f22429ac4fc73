//! The log-log figure of `rlsp bench scaling`: one panel per parameter,
//! one line per kernel.

use super::{Series, SWEEPS};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp_figures::{Draw, FONT};

pub(super) struct Chart<'a> {
    pub(super) series: &'a [Series],
}

impl Draw for Chart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((2, 2));
        for (p, area) in panels.iter().enumerate() {
            let mine: Vec<&Series> = self.series.iter().filter(|s| s.parameter == p).collect();
            let (lo, hi) = mine
                .iter()
                .flat_map(|s| s.seconds.iter().copied())
                .fold((f64::INFINITY, 0.0f64), |(a, b), t| (a.min(t), b.max(t)));
            let xs = &mine[0].sizes;
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("time against {} (log-log)", SWEEPS[p].0),
                    (FONT, 22),
                )
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    (xs[0] * 0.8..xs[xs.len() - 1] * 1.25).log_scale(),
                    (lo * 0.5..hi * 2.0).log_scale(),
                )?;
            chart
                .configure_mesh()
                .x_desc(SWEEPS[p].0)
                .y_desc("seconds (per call, AUP sweep, NUTS gradient)")
                .label_style((FONT, 15))
                .draw()?;
            for (i, s) in mine.iter().enumerate() {
                let c = rlsp_figures::color(i);
                let pts: Vec<(f64, f64)> = s
                    .sizes
                    .iter()
                    .copied()
                    .zip(s.seconds.iter().copied())
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                    .label(format!("{} (slope {:.2})", s.kernel, s.slope))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                chart.draw_series(pts.iter().map(|&q| Circle::new(q, 4, c.filled())))?;
            }
            rlsp_figures::legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
        }
        Ok(())
    }
}
