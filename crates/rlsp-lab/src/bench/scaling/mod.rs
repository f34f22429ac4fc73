//! `rlsp bench scaling`: the cost model measured. Each kernel (the
//! adjoint gradient, soft value iteration, the deviation, relative
//! reachability and AUP penalties, a short NUTS run) is timed on random
//! stochastic MDPs while one of |S|, H, |A| and F grows and the others stay
//! at a base size; the slope of log time against log size, fitted by least
//! squares, is the measured exponent, printed beside the one the
//! algorithm's stated complexity predicts, and drawn as a log-log figure.

mod chart;
mod work;

use anyhow::Result;
use chart::Chart;
use rlsp::inference::{GradientAlgorithm, Nuts, NutsParams};
use rlsp::penalties::{feature_deviation, relative_reachability, Auxiliary, Baseline};
use rlsp::planning::{value_iteration, Reward};
use rlsp::{InferenceProblem, Initial, Prior, TabularMdp};
use rlsp_figures::{register_fonts, save};
use serde_json::json;
pub use work::{CoverageWork, SweepWork};

/// The base sizes: states, horizon, actions, features.
const BASE: [usize; 4] = [4096, 20, 4, 8];
/// The sizes each parameter takes in turn. The stated costs count
/// operations; time follows them only while the cost of one operation
/// stays put, so the |S| sweep starts where the kernels' tables already
/// overflow a core's L2 cache (1 MiB here; AUP's sweeps over 1,024 to
/// 8,192 states measured |S|^1.19 per sweep, crossing it), and the |A|
/// sweep where the per-pair work outweighs the per-state work (soft value
/// iteration's `ln` per state is worth about two pairs: |A| in 4..32
/// measured |A|^0.82).
const SWEEPS: [(&str, [usize; 4]); 4] = [
    ("states", [4096, 8192, 16384, 32768]),
    ("horizon", [5, 10, 20, 40]),
    ("actions", [8, 16, 32, 64]),
    ("features", [8, 32, 128, 512]),
];
/// Successors per state-action pair (at most), and how far they reach: a
/// band keeps the states reachable in H steps a window of the chain, as in
/// a grid world, whatever |S| is.
const SUCCESSORS: usize = 3;
const BAND: usize = 8;

/// What a kernel's stated cost predicts for one parameter's slope.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stated {
    /// A fixed exponent.
    Exponent(f64),
    /// The slope of the work the kernel counts as it runs
    /// ([`counted_work`]): where the cost is a sum of terms that grow at
    /// different rates, or with sizes the data set (the reachable
    /// support, the live columns), the count says how far each term went.
    Counted,
    /// Two terms compete and nothing is counted: no prediction.
    Competing,
}

use Stated::{Competing, Counted, Exponent};

/// The kernels, with what their stated cost predicts for each parameter.
/// Alice's start is known, so the gradient (and NUTS) work on the states
/// she can reach in H steps ([`rlsp::inference::reachable`]): with the
/// band that window is about 2 x BAND x H states, whatever |S| is. AUP is
/// timed per sweep of each kind and NUTS per gradient evaluation ([`counts`]): how many
/// of those a run takes is set by the values' convergence and the
/// posterior's shape, not by a size.
const KERNELS: [(&str, [Stated; 4]); 8] = [
    // O(H nnz) on the reachable window (about H states wide: H^2), plus
    // one O(window x F) contraction.
    (
        "gradient",
        [Exponent(0.0), Exponent(2.0), Exponent(1.0), Competing],
    ),
    // O(H nnz(P)) on every state, after the O(|S| F) reward.
    (
        "planning",
        [Exponent(1.0), Exponent(1.0), Exponent(1.0), Competing],
    ),
    // O(|S| F): one distance per state.
    (
        "deviation",
        [Exponent(1.0), Exponent(0.0), Exponent(0.0), Exponent(1.0)],
    ),
    // Relative reachability, each phase timed apart (`CoverageWork`'s
    // seconds): the coverage steps, at most O(H nnz(P) |columns|) but less
    // where few states are live, and the shortfall sums, O(|support|
    // (|live| |columns| + |S| |blocks|)) with the support and the states
    // live at the last step (a dead state's shortfall is one sum per
    // support state). The support, the columns and the live states grow
    // with |S|, H and |A| by how each random MDP spreads, which the kernel
    // counts (`CoverageWork::{coverage,shortfall}_operations`).
    ("reach coverage", [Counted, Counted, Counted, Exponent(0.0)]),
    (
        "reach shortfall",
        [Counted, Counted, Counted, Exponent(0.0)],
    ),
    // Per sweep, over every state the robot can reach (a closure the MDP
    // sets; counted, as `SweepWork::rows`): an improvement reads every
    // action, O(nnz(P) m); an evaluation one action per state and reward,
    // O(|S| m k), whatever |A| is. Timed apart (`SweepWork`'s seconds),
    // each kind has one exponent; H sets only where the robot can act.
    (
        "aup improve",
        [Counted, Exponent(0.0), Exponent(1.0), Exponent(0.0)],
    ),
    (
        "aup evaluate",
        [Counted, Exponent(0.0), Exponent(0.0), Exponent(0.0)],
    ),
    // Per gradient evaluation: the gradient's cost, plus O(F) per step.
    (
        "nuts",
        [Exponent(0.0), Exponent(2.0), Exponent(1.0), Competing],
    ),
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

/// The gradient's and NUTS's problem on `m`: Alice starts at the middle
/// state, H = size's horizon, a state she can reach observed, a Gaussian
/// prior of std 0.5.
fn known_start_problem(m: &TabularMdp, size: [usize; 4]) -> Result<InferenceProblem<'_>> {
    let (h, start) = (size[1], m.n_states() / 2);
    let observed = rlsp::testing::reachable_state(m, start, h);
    let prior = Prior::Gaussian {
        mean: vec![0.0; size[3]],
        std: 0.5,
    };
    Ok(InferenceProblem::new(
        m,
        observed,
        &Initial::Known(start),
        h,
        1.0,
        prior,
    )?)
}

fn mdp(size: [usize; 4]) -> TabularMdp {
    let [n, _, na, f] = size;
    rlsp::testing::random_mdp_within(n as u64 ^ 0x5ca1e, n, na, f, SUCCESSORS, BAND)
}

/// The kernels whose bytes moved are reported at the base size.
const BANDWIDTH: [&str; 6] = [
    "gradient",
    "planning",
    "deviation",
    "reachability",
    "aup",
    "nuts",
];

/// The kernel's AUP penalty (stepwise, the default auxiliary rewards and
/// discount) and its sweeps.
fn stepwise_aup(
    m: &TabularMdp,
    start: usize,
    h: usize,
) -> Result<(rlsp::penalties::Penalty, SweepWork)> {
    Ok(rlsp::penalties::attainable_utility_counted(
        m,
        start,
        h,
        Auxiliary::default(),
        0.99,
        Baseline::Stepwise,
    )?)
}

/// A kernel timed in two phases by its own clock: relative reachability
/// (coverage steps, shortfall sums) or AUP (improvement sweeps, evaluation
/// sweeps, each per sweep).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phased {
    Reach,
    Aup,
}

/// The phased kernel and phase of a kernel's name.
fn phase_of(kernel: &str) -> Option<(Phased, usize)> {
    match kernel {
        "reach coverage" => Some((Phased::Reach, 0)),
        "reach shortfall" => Some((Phased::Reach, 1)),
        "aup improve" => Some((Phased::Aup, 0)),
        "aup evaluate" => Some((Phased::Aup, 1)),
        _ => None,
    }
}

/// One run's seconds in each phase, and the work counted in each: word
/// operations for reachability (`CoverageWork::{coverage,shortfall}_operations`),
/// the states each sweep visits for AUP.
fn phased_run(kernel: Phased, m: &TabularMdp, start: usize, h: usize) -> Result<[[f64; 2]; 2]> {
    Ok(match kernel {
        Phased::Reach => {
            let (_, w): (_, CoverageWork) =
                rlsp::penalties::relative_reachability_counted(m, start, h)?;
            [
                [w.coverage_seconds, w.shortfall_seconds],
                [w.coverage_operations(), w.shortfall_operations()],
            ]
        }
        Phased::Aup => {
            let (_, w) = stepwise_aup(m, start, h)?;
            [
                [
                    w.improvement_seconds / w.improvements as f64,
                    w.evaluation_seconds / w.evaluations as f64,
                ],
                [w.rows as f64; 2],
            ]
        }
    })
}

/// A phased kernel, a size, its seconds and its counted work per phase.
type Measured = (Phased, [usize; 4], [[f64; 2]; 2]);

/// [`phases`]' measurements in this run (cleared when a run starts: all of
/// them are taken on its one-thread pool).
static MEASURED: std::sync::Mutex<Vec<Measured>> = std::sync::Mutex::new(Vec::new());

/// A phased kernel's seconds per phase at `size` (medians over three runs
/// after a warm-up) and its counted work per phase; both phases come from
/// the same runs, kept per kernel and size.
fn phases(kernel: Phased, size: [usize; 4]) -> Result<[[f64; 2]; 2]> {
    let lock = || MEASURED.lock().expect("no panic while held");
    if let Some(&(_, _, found)) = lock().iter().find(|&&(k, s, _)| k == kernel && s == size) {
        return Ok(found);
    }
    let m = mdp(size);
    let (h, start) = (size[1], m.n_states() / 2);
    let [_, counted] = phased_run(kernel, &m, start, h)?;
    let mut runs = Vec::new();
    for _ in 0..3 {
        runs.push(phased_run(kernel, &m, start, h)?[0]);
    }
    let median = |i: usize| {
        let mut x: Vec<f64> = runs.iter().map(|r| r[i]).collect();
        x.sort_by(f64::total_cmp);
        x[1]
    };
    let found = [[median(0), median(1)], counted];
    lock().push((kernel, size, found));
    Ok(found)
}

/// Seconds of one run of `kernel` at `size`: the median of five samples
/// after one warm-up run, each sample the mean of enough runs to take 20
/// ms. The gradient and NUTS are timed after the problem's setup.
fn time_kernel(kernel: &str, size: [usize; 4]) -> Result<f64> {
    if let Some((phased, phase)) = phase_of(kernel) {
        return Ok(phases(phased, size)?[0][phase]);
    }
    let m = mdp(size);
    let h = size[1];
    let theta: Vec<f64> = (0..size[3]).map(|i| ((i % 5) as f64 - 2.0) / 4.0).collect();
    let start = m.n_states() / 2;
    let ip = known_start_problem(&m, size)?;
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
                stepwise_aup(&m, start, h)?;
            }
            _ => {
                short_nuts()?.run(&ip)?;
            }
        }
        Ok(())
    };
    // Five samples of enough runs for 20 ms each, after one warm-up run:
    // with three of 10 ms, the gradient's flat |S| slope (0.2 ms a call)
    // came out anywhere from -0.35 to +0.24 on this shared machine.
    crate::bench::per_call(0.02, 5, run)
}

/// The kernels whose bytes moved are modelled (each table read or written
/// once per step at least), with that model at `size`: the gradient's
/// (`inference::adjoint::bytes_touched` on the states Alice can reach),
/// soft value iteration's (`planning::traffic`), the deviation's (the
/// feature table read, one distance written per state), NUTS's (its
/// gradient's times the gradients it evaluated) and relative
/// reachability's (its coverage rows written and read once, its transition
/// entries and each block's shortfalls read once: the counts its kernel
/// reports) and AUP's (per sweep counted, the transition entries of every
/// action or of one, the values and the actions: `SweepWork::bytes`).
fn bytes_moved(kernel: &str, size: [usize; 4]) -> Result<Option<f64>> {
    let m = mdp(size);
    let h = size[1];
    let start = m.n_states() / 2;
    let problem = || known_start_problem(&m, size);
    let gradient =
        |ip: &InferenceProblem<'_>| rlsp::inference::adjoint::bytes_touched(ip.active_mdp(), h);
    Ok(match kernel {
        "gradient" => Some(gradient(&problem()?)),
        "planning" => Some(rlsp::planning::traffic::bytes_touched(&m, h)),
        "deviation" => Some((m.features().bytes() + 8 * m.n_states()) as f64),
        "reachability" => Some(
            rlsp::penalties::relative_reachability_counted::<CoverageWork>(&m, start, h)?
                .1
                .bytes(),
        ),
        "nuts" => {
            let ip = problem()?;
            let samples = short_nuts()?.run(&ip)?;
            Some(gradient(&ip) * samples.gradient_evaluations as f64)
        }
        "aup" => Some(stepwise_aup(&m, start, h)?.1.bytes()),
        _ => None,
    })
}

/// What one run of `kernel` at `size` counts: how many of the units its
/// stated cost is per (AUP's sweeps and NUTS's gradient evaluations, whose
/// numbers the values' convergence and the posterior's shape set; 1 for
/// the other kernels), and, for the [`Counted`] predictions, the work per
/// unit: relative reachability's word operations in each phase (the
/// coverage's rows and transition entries, the shortfalls:
/// `CoverageWork::{coverage,shortfall}_operations`), the states each AUP
/// sweep visits (`SweepWork::rows`).
fn counts(kernel: &str, size: [usize; 4]) -> Result<(f64, Option<f64>)> {
    if let Some((phased, phase)) = phase_of(kernel) {
        return Ok((1.0, Some(phases(phased, size)?[1][phase])));
    }
    Ok(match kernel {
        "nuts" => {
            let m = mdp(size);
            let ip = known_start_problem(&m, size)?;
            let samples = short_nuts()?.run(&ip)?;
            (samples.gradient_evaluations as f64, None)
        }
        _ => (1.0, None),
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
    stated: Stated,
    /// The predicted slope: the exponent, or the counted work's slope.
    predicted: Option<f64>,
}

impl Series {
    /// Whether the measured slope is within 0.15 of the prediction.
    fn agrees(&self) -> Option<bool> {
        self.predicted.map(|e| (self.slope - e).abs() <= 0.15)
    }
}

/// `rlsp bench scaling`
pub fn bench_scaling(out: Option<&std::path::Path>, json_out: bool) -> Result<()> {
    let mut series = Vec::new();
    MEASURED.lock().expect("no panic while held").clear();
    let task = rlsp::progress::Task::start(
        "scaling (kernel x parameter x size)",
        (KERNELS.len() * SWEEPS.len() * 4) as u64,
    );
    // One worker thread: the slopes measure work, which a kernel that
    // turns parallel above some size would hide (AUP's sweeps from 2^15
    // values on, for instance); the bandwidth below uses every core.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    // One untimed pass over the first sweep before anything is kept: the
    // first measurements of a fresh process (the gradient's, at the
    // smallest |S|) came out slow, giving its flat |S| slope -0.28 to
    // -0.35 in half the runs.
    one.install(|| -> Result<()> {
        for &v in &SWEEPS[0].1 {
            let mut size = BASE;
            size[0] = v;
            time_kernel(KERNELS[0].0, size)?;
        }
        Ok(())
    })?;
    for (kernel, stated) in KERNELS {
        for (p, (_, values)) in SWEEPS.iter().enumerate() {
            let mut seconds = Vec::new();
            let mut work = Vec::new();
            for &v in values {
                let mut size = BASE;
                size[p] = v;
                one.install(|| -> Result<()> {
                    let (units, counted) = counts(kernel, size)?;
                    seconds.push(time_kernel(kernel, size)? / units);
                    work.extend(counted);
                    Ok(())
                })?;
                task.advance(1);
            }
            let sizes: Vec<f64> = values.iter().map(|&v| v as f64).collect();
            assert!(stated[p] != Counted || work.len() == sizes.len());
            let predicted = match stated[p] {
                Exponent(e) => Some(e),
                Counted => Some(slope(&sizes, &work)),
                Competing => None,
            };
            series.push(Series {
                kernel,
                parameter: p,
                slope: slope(&sizes, &seconds),
                sizes,
                seconds,
                stated: stated[p],
                predicted,
            });
        }
    }
    drop(task);
    let stream = crate::bench::stream_bandwidth();
    let mut traffic = Vec::new();
    for kernel in BANDWIDTH {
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
                    // The predicted slope (null where terms compete),
                    // and what it comes from.
                    "stated": s.predicted,
                    "prediction": match s.stated {
                        Exponent(_) => "exponent",
                        Counted => "counted work",
                        Competing => "competing terms",
                    },
                    "agrees": s.agrees(),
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
        return crate::print_json(&json!({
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
    println!("measured slope of log time against log size, one thread (reachability per phase, aup per sweep of each kind, nuts per gradient evaluation)");
    println!("in brackets the stated exponent, or with two decimals the slope of the work the kernel counted; - where two terms compete; * more than 0.15 from it");
    print!("{:<16}", "kernel");
    for (name, _) in SWEEPS {
        print!(" {name:>13}");
    }
    println!();
    for (kernel, _) in KERNELS {
        print!("{kernel:<16}");
        for s in series.iter().filter(|s| s.kernel == kernel) {
            let stated = match (s.stated, s.predicted) {
                (Exponent(e), _) => format!("{e:.0}"),
                (Counted, Some(e)) => format!("{e:.2}"),
                _ => "-".to_string(),
            };
            let mark = if s.agrees() == Some(false) { '*' } else { ' ' };
            print!(" {:>6.2}{mark}[{stated:>4}]", s.slope);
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
    if let Some(f) = figure {
        println!("figure: {f}");
    }
    Ok(())
}

#[cfg(test)]
mod tests;
