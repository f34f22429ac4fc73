//! The line charts of the horizon, combination and sampling experiments.

use super::*;

/// Section 5.4: hard score against T = H_A + 1, log scale.
pub(super) struct HorizonChart<'a> {
    pub(super) records: &'a [Record],
}

impl Draw for HorizonChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let hard: Vec<&Record> = self
            .records
            .iter()
            .filter(|r| r.robot_temperature == 0.0)
            .collect();
        let y = score_range(hard.iter().map(|r| r.score));
        let mut chart = ChartBuilder::on(root)
            .caption(
                "RLSP with a uniform prior over s_-T: score against Alice's assumed horizon",
                caption_font(),
            )
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d((0.9f64..110f64).log_scale(), y)?;
        chart
            .configure_mesh()
            .x_desc("assumed horizon T = H_A + 1 (states, log scale)")
            .y_desc("score (hard evaluation, 20 states)")
            .axis_desc_style((FONT, 20))
            .label_style((FONT, 18))
            .draw()?;
        for (i, p) in HORIZON_PROBLEMS.iter().enumerate() {
            let c = color(i);
            let points: Vec<(f64, f64)> = HORIZON_VALUES
                .iter()
                .filter_map(|&h| {
                    hard.iter()
                        .find(|r| r.problem == *p && r.horizon == h)
                        .map(|r| ((h + 1) as f64, r.score))
                })
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), c.stroke_width(3)))?
                .label(*p)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
            chart.draw_series(points.iter().map(|&pt| Circle::new(pt, 5, c.filled())))?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerLeft, 18)?;
        Ok(())
    }
}

/// Appendix D: three panels (temperatures 0, 0.1, 0.5), score against the
/// prior std (log scale), Additive solid and Bayesian dashed.
pub(super) struct CombinationChart<'a> {
    pub(super) records: &'a [Record],
}

impl Draw for CombinationChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let panels = root.split_evenly((1, 3));
        for (panel, temperature) in panels.iter().zip([0.0, 0.1, 0.5]) {
            let rows: Vec<&Record> = self
                .records
                .iter()
                .filter(|r| r.robot_temperature == temperature)
                .collect();
            let y = score_range(rows.iter().map(|r| r.score));
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("robot temperature {temperature}"), caption_font())
                .margin(15)
                .x_label_area_size(55)
                .y_label_area_size(70)
                .build_cartesian_2d((0.04f64..12f64).log_scale(), y)?;
            chart
                .configure_mesh()
                .x_desc("prior standard deviation (log scale)")
                .y_desc("score")
                .axis_desc_style((FONT, 18))
                .label_style((FONT, 16))
                .draw()?;
            for (i, (p, _)) in COMBINATION_PROBLEMS.iter().enumerate() {
                let c = color(i);
                for combination in ["additive", "bayesian"] {
                    let points: Vec<(f64, f64)> = rows
                        .iter()
                        .filter(|r| r.problem == *p && r.combination == Some(combination))
                        .filter_map(|r| Some((r.prior_std?, r.score)))
                        .collect();
                    let label = format!("{} {combination}", short_name(p));
                    if combination == "additive" {
                        chart
                            .draw_series(LineSeries::new(points.clone(), c.stroke_width(3)))?
                            .label(label)
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                            });
                        chart
                            .draw_series(points.iter().map(|&pt| Circle::new(pt, 4, c.filled())))?;
                    } else {
                        chart
                            .draw_series(DashedLineSeries::new(
                                points.clone(),
                                8,
                                6,
                                c.stroke_width(2),
                            ))?
                            .label(label)
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 10, y)], c.stroke_width(2))
                            });
                        chart.draw_series(
                            points
                                .iter()
                                .map(|&pt| TriangleMarker::new(pt, 5, c.stroke_width(2))),
                        )?;
                    }
                }
            }
            legend(&mut chart, SeriesLabelPosition::LowerRight, 15)?;
        }
        Ok(())
    }
}

/// Appendix C: per problem, the score of each seed for the sampler and for
/// gradient RLSP.
pub(super) struct SamplingChart<'a> {
    pub(super) records: &'a [Record],
}

impl Draw for SamplingChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let y = score_range(self.records.iter().map(|r| r.score));
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Posterior mean (MCMC) versus gradient RLSP, seeds 0-4",
                caption_font(),
            )
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5f64..5.5f64, y)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(7)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && (0.0..6.0).contains(&i) {
                    short_name(rlsp::PROBLEM_NAMES[i as usize]).to_string()
                } else {
                    String::new()
                }
            })
            .x_desc("problem")
            .y_desc("score (hard evaluation)")
            .axis_desc_style((FONT, 20))
            .label_style((FONT, 18))
            .draw()?;
        for (k, (method, label, offset)) in [
            ("sampling", "MCMC posterior mean", -0.15),
            ("rlsp", "gradient RLSP", 0.15),
        ]
        .into_iter()
        .enumerate()
        {
            let c = color(k);
            let points: Vec<(f64, f64)> = self
                .records
                .iter()
                .filter(|r| r.method == method)
                .filter_map(|r| {
                    let i = rlsp::PROBLEM_NAMES.iter().position(|p| *p == r.problem)?;
                    let jitter = (r.seed.unwrap_or(0) as f64 - 2.0) * 0.03;
                    Some((i as f64 + offset + jitter, r.score))
                })
                .collect();
            chart
                .draw_series(points.iter().map(|&pt| Circle::new(pt, 6, c.filled())))?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 8, y), 6, c.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight, 18)?;
        Ok(())
    }
}
