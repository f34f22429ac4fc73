//! `rlsp bench --scaling`: the cost model measured. Each kernel (the
//! adjoint gradient, soft value iteration, the deviation, relative
//! reachability and AUP penalties, a short NUTS run) is timed on random
//! stochastic MDPs while one of |S|, H, |A| and F grows and the others stay
//! at a base size; the slope of log time against log size, fitted by least
//! squares, is the measured exponent, printed beside the one the
//! algorithm's stated complexity predicts, and drawn as a log-log figure.

use crate::reproduce::plots::{register_fonts, save, Draw, FONT};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp::inference::{GradientAlgorithm, Nuts, NutsParams};
use rlsp::penalties::{
    attainable_utility, feature_deviation, relative_reachability, Auxiliary, Baseline,
};
use rlsp::planning::{value_iteration, Reward};
use rlsp::{InferenceProblem, Initial, Prior, TabularMdp};
use serde_json::json;

/// The base sizes: states, horizon, actions, features.
const BASE: [usize; 4] = [4096, 20, 4, 8];
/// The sizes each parameter takes in turn.
const SWEEPS: [(&str, [usize; 4]); 4] = [
    ("states", [1024, 2048, 4096, 8192]),
    ("horizon", [5, 10, 20, 40]),
    ("actions", [2, 4, 8, 16]),
    ("features", [4, 16, 64, 256]),
];
/// Successors per state-action pair (at most), and how far they reach: a
/// band keeps the states reachable in H steps a window of the chain, as in
/// a grid world, whatever |S| is.
const SUCCESSORS: usize = 3;
const BAND: usize = 8;

/// The kernels, with the exponent of each parameter in their stated cost
/// (`None` where two terms of the cost compete, so no single exponent is
/// stated). Alice's start is known, so the gradient (and NUTS) work on the
/// states she can reach in H steps ([`rlsp::inference::reachable`]): with
/// the band that window is about 2 x BAND x H states, whatever |S| is.
const KERNELS: [(&str, [Option<f64>; 4]); 6] = [
    // O(H nnz) on the reachable window (about H states wide: H^2), plus
    // one O(window x F) contraction.
    ("gradient", [Some(0.0), Some(2.0), Some(1.0), None]),
    // O(H nnz(P)) on every state, after the O(|S| F) reward.
    ("planning", [Some(1.0), Some(1.0), Some(1.0), None]),
    // O(|S| F): one distance per state.
    ("deviation", [Some(1.0), Some(0.0), Some(0.0), Some(1.0)]),
    // The shortfall sums, O(|support| |S| |columns|), plus the coverage, at
    // most O(H nnz(P) |columns|) (less where few states are live); the
    // band makes |support| and |columns| grow with H, not |S|: H^2 |S|.
    // Neither sum grows with |A| (so no one exponent in |A|).
    ("reachability", [Some(1.0), Some(2.0), None, Some(0.0)]),
    // Discounted auxiliary values by sweeps over every state until they
    // converge (a count set by the discount and the tolerance, not by H),
    // then the penalty: O(sweeps nnz(P)); H sets only which states the
    // robot can act in.
    ("aup", [Some(1.0), Some(0.0), Some(1.0), Some(0.0)]),
    // Draws x leapfrog steps x one gradient (as the gradient's), and more
    // steps per draw as F grows.
    ("nuts", [Some(0.0), Some(2.0), Some(1.0), None]),
];

/// The NUTS kernel's run: one chain of 20 warm-up and 20 kept draws.
fn short_nuts() -> Result<Nuts> {
    Ok(Nuts::new(NutsParams {
        draws: 20,
        tune: 20,
        chains: 1,
        ..NutsParams::default()
    })?)
}

fn mdp(size: [usize; 4]) -> TabularMdp {
    let [n, _, na, f] = size;
    rlsp::testing::random_mdp_within(n as u64 ^ 0x5ca1e, n, na, f, SUCCESSORS, BAND)
}

/// Seconds of one run of `kernel` at `size`: the median of three samples
/// after one warm-up run, each sample the mean of enough runs to take 10
/// ms. The gradient and NUTS are timed after the problem's setup.
fn time_kernel(kernel: &str, size: [usize; 4]) -> Result<f64> {
    let m = mdp(size);
    let h = size[1];
    let theta: Vec<f64> = (0..size[3]).map(|i| ((i % 5) as f64 - 2.0) / 4.0).collect();
    let start = m.n_states() / 2;
    let observed = rlsp::testing::reachable_state(&m, start, h);
    let ip = InferenceProblem::new(
        &m,
        observed,
        &Initial::Known(start),
        h,
        1.0,
        Prior::Gaussian {
            mean: vec![0.0; size[3]],
            std: 0.5,
        },
    )?;
    let run = || -> Result<()> {
        match kernel {
            "gradient" => {
                ip.log_likelihood_gradient(&theta, GradientAlgorithm::Adjoint)?;
            }
            "planning" => {
                value_iteration(&m, Reward::Stationary(&m.reward(&theta)?), h, 1.0)?;
            }
            "deviation" => {
                std::hint::black_box(feature_deviation(&m, start));
            }
            "reachability" => {
                relative_reachability(&m, start, h)?;
            }
            "aup" => {
                attainable_utility(&m, start, h, Auxiliary::default(), 0.99, Baseline::Stepwise)?;
            }
            _ => {
                short_nuts()?.run(&ip)?;
            }
        }
        Ok(())
    };
    // Three samples of enough runs for 10 ms each, after one warm-up run.
    crate::bench::per_call(0.01, 3, run)
}

/// The kernels whose bytes moved are modelled (each table read or written
/// once per step at least), with that model at `size`: the gradient's
/// (`inference::adjoint::bytes_touched` on the states Alice can reach),
/// soft value iteration's (`planning::traffic`), the deviation's (the
/// feature table read, one distance written per state), NUTS's (its
/// gradient's times the gradients it evaluated) and relative
/// reachability's (its coverage rows written and read once, its transition
/// entries and each block's shortfalls read once: the counts its kernel
/// reports). AUP has no such model here: its auxiliary sweeps run for
/// counts set inside the kernel.
fn bytes_moved(kernel: &str, size: [usize; 4]) -> Result<Option<f64>> {
    let m = mdp(size);
    let h = size[1];
    let start = m.n_states() / 2;
    let observed = rlsp::testing::reachable_state(&m, start, h);
    let prior = Prior::Gaussian {
        mean: vec![0.0; size[3]],
        std: 0.5,
    };
    let ip = InferenceProblem::new(&m, observed, &Initial::Known(start), h, 1.0, prior)?;
    let gradient = rlsp::inference::adjoint::bytes_touched(ip.active_mdp(), h);
    Ok(match kernel {
        "gradient" => Some(gradient),
        "planning" => Some(rlsp::planning::traffic::bytes_touched(&m, h)),
        "deviation" => Some((m.features().bytes() + 8 * m.n_states()) as f64),
        "reachability" => Some(
            rlsp::penalties::relative_reachability_work(&m, start, h)?
                .1
                .bytes(),
        ),
        "nuts" => {
            let samples = short_nuts()?.run(&ip)?;
            Some(gradient * samples.gradient_evaluations() as f64)
        }
        _ => None,
    })
}

/// Least-squares slope of log y against log x.
fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let lx: Vec<f64> = xs.iter().map(|x| x.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|y| y.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// One kernel's times along one sweep, and the fitted slope.
struct Series {
    kernel: &'static str,
    parameter: usize,
    sizes: Vec<f64>,
    seconds: Vec<f64>,
    slope: f64,
    stated: Option<f64>,
}

/// `rlsp bench --scaling`
pub fn bench_scaling(out: Option<&std::path::Path>, json_out: bool) -> Result<()> {
    let mut series = Vec::new();
    let task = rlsp::progress::Task::start(
        "scaling (kernel x parameter x size)",
        (KERNELS.len() * SWEEPS.len() * 4) as u64,
    );
    for (kernel, stated) in KERNELS {
        for (p, (_, values)) in SWEEPS.iter().enumerate() {
            let mut seconds = Vec::new();
            for &v in values {
                let mut size = BASE;
                size[p] = v;
                seconds.push(time_kernel(kernel, size)?);
                task.advance(1);
            }
            let sizes: Vec<f64> = values.iter().map(|&v| v as f64).collect();
            series.push(Series {
                kernel,
                parameter: p,
                slope: slope(&sizes, &seconds),
                sizes,
                seconds,
                stated: stated[p],
            });
        }
    }
    drop(task);
    let stream = crate::bench::stream_bandwidth();
    let mut traffic = Vec::new();
    for (kernel, _) in KERNELS {
        if let Some(bytes) = bytes_moved(kernel, BASE)? {
            let seconds = time_kernel(kernel, BASE)?;
            traffic.push((kernel, bytes, seconds));
        }
    }
    let figure = match out {
        Some(dir) => {
            register_fonts()?;
            std::fs::create_dir_all(dir)?;
            let f = save(
                dir,
                "scaling",
                "Cost against size",
                (1400, 1000),
                &Chart { series: &series },
            )?;
            Some(dir.join(f.png).display().to_string())
        }
        None => None,
    };
    if json_out {
        let rows: Vec<_> = series
            .iter()
            .map(|s| {
                json!({
                    "kernel": s.kernel,
                    "parameter": SWEEPS[s.parameter].0,
                    "sizes": s.sizes,
                    "seconds": s.seconds,
                    "slope": s.slope,
                    "stated": s.stated,
                    "agrees": s.stated.map(|e| (s.slope - e).abs() <= 0.15),
                })
            })
            .collect();
        let bandwidth: Vec<_> = traffic
            .iter()
            .map(|&(kernel, bytes, seconds)| {
                json!({
                    "kernel": kernel,
                    "bytes": bytes,
                    "seconds": seconds,
                    "bytes_per_second": bytes / seconds,
                    "stream_fraction": bytes / seconds / stream,
                })
            })
            .collect();
        return crate::commands::print_json(&json!({
            "base": {"states": BASE[0], "horizon": BASE[1], "actions": BASE[2], "features": BASE[3],
                     "successors": SUCCESSORS, "band": BAND},
            "rows": rows,
            "stream_bytes_per_second": stream,
            "bandwidth": bandwidth,
            "figure": figure,
        }));
    }
    println!(
        "random stochastic MDPs, up to {SUCCESSORS} successors within {BAND} states; base |S| {}, H {}, |A| {}, F {}",
        BASE[0], BASE[1], BASE[2], BASE[3]
    );
    println!("measured slope of log time against log size (stated exponent in brackets; - where two terms compete; * more than 0.15 from it)");
    print!("{:<13}", "kernel");
    for (name, _) in SWEEPS {
        print!(" {name:>14}");
    }
    println!();
    for (kernel, _) in KERNELS {
        print!("{kernel:<13}");
        for s in series.iter().filter(|s| s.kernel == kernel) {
            let (stated, mark) = match s.stated {
                None => ("-".to_string(), ' '),
                Some(e) if (s.slope - e).abs() <= 0.15 => (format!("{e:.0}"), ' '),
                Some(e) => (format!("{e:.0}"), '*'),
            };
            print!(" {:>8.2}{mark}[{stated:>1}]", s.slope);
        }
        println!();
    }
    println!(
        "bytes moved at the base size (each table read or written once per step at least) against a streaming copy of {:.1} GB/s",
        stream / 1e9
    );
    println!(
        "{:<13} {:>12} {:>12} {:>9} {:>8}",
        "kernel", "MB", "seconds", "GB/s", "stream"
    );
    for (kernel, bytes, seconds) in &traffic {
        println!(
            "{kernel:<13} {:>12.3} {:>12.6} {:>9.2} {:>7.1}%",
            bytes / 1e6,
            seconds,
            bytes / seconds / 1e9,
            100.0 * bytes / seconds / stream
        );
    }
    println!("aup: no bytes model (its sweeps run for counts set inside the kernel)");
    if let Some(f) = figure {
        println!("figure: {f}");
    }
    Ok(())
}

struct Chart<'a> {
    series: &'a [Series],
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
                .y_desc("seconds")
                .label_style((FONT, 15))
                .draw()?;
            for (i, s) in mine.iter().enumerate() {
                let c = crate::reproduce::plots::color(i);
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
            crate::reproduce::plots::legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_of_a_power_law_is_its_exponent() {
        let xs = [1024.0, 2048.0, 4096.0, 8192.0];
        for e in [0.0, 1.0, 2.0, 0.5] {
            let ys: Vec<f64> = xs.iter().map(|x: &f64| 3e-4 * x.powf(e)).collect();
            assert!((slope(&xs, &ys) - e).abs() < 1e-12, "{e}");
        }
    }
}
