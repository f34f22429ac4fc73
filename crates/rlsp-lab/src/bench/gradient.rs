//! `rlsp bench`: seconds per gradient (adjoint and the paper's DP), peak
//! heap, and the adjoint pass's effective memory bandwidth next to the
//! machine's own streaming bandwidth.

use anyhow::Result;
use rlsp::inference::{adjoint, GradientAlgorithm};
use rlsp::options::StartKind as Start;
use rlsp::planning::MAX_POLICY_ENTRIES;
use rlsp::{InferenceProblem, Initial, Prior, Problem};
use serde_json::json;
use std::time::Instant;

/// One benchmark case: a problem, Alice's start and horizon.
struct Case {
    problem: &'static str,
    start: Start,
    horizon: Option<usize>,
    /// Whether the DP column is run (not where it would take hours).
    dp: bool,
}

const fn case(problem: &'static str, start: Start, horizon: Option<usize>) -> Case {
    Case {
        problem,
        start,
        horizon,
        dp: true,
    }
}

/// A case without the DP column: the paper's DP is O(H nnz(P) F), hours
/// on a million one-hot states or 32 million stochastic transitions.
const fn adjoint_only(problem: &'static str, start: Start) -> Case {
    Case {
        dp: false,
        ..case(problem, start, None)
    }
}

/// The default table: the paper's problems, long horizons, and the
/// scalable families at H_A = 20.
const CASES: &[Case] = &[
    case("room/default", Start::Known, None),
    case("train/default", Start::Known, None),
    case("apples/default", Start::Known, None),
    case("apples/default", Start::Uniform, None),
    case("apples/default", Start::Uniform, Some(99)),
    case("batteries/hard", Start::Uniform, Some(99)),
    case("apples/grid-8-4", Start::Uniform, None),
    case("room/grid-32-6-onehot", Start::Known, None),
    case("room/grid-32-6-onehot", Start::Uniform, None),
    case("room/grid-64-8", Start::Known, None),
    case("room/grid-64-8", Start::Uniform, None),
    adjoint_only("room/grid-64-8-onehot", Start::Known),
    adjoint_only("room/grid-64-8-onehot", Start::Uniform),
    adjoint_only("apples/grid-16-5", Start::Uniform),
];

/// `--quick`: small cases only (for CI smoke runs).
const QUICK: &[Case] = &[
    case("room/default", Start::Known, None),
    case("apples/default", Start::Uniform, None),
    case("room/grid-16-4-onehot", Start::Uniform, None),
];

/// Median wall time of `f` over enough repetitions to fill about
/// `budget` seconds (at least one, at most nine).
pub fn time<T>(budget: f64, mut f: impl FnMut() -> Result<T>) -> Result<(f64, T)> {
    let mut times = Vec::new();
    let mut out;
    let started = Instant::now();
    loop {
        let t = Instant::now();
        out = f()?;
        times.push(t.elapsed().as_secs_f64());
        if started.elapsed().as_secs_f64() >= budget || times.len() == 9 {
            break;
        }
    }
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], out))
}

/// Seconds per call of `f`: the median of `batches` batches, each of as
/// many calls as fill about `batch_seconds` (counted from one warm-up
/// call), so that a microsecond kernel is not timed at the clock's
/// resolution.
pub fn per_call(
    batch_seconds: f64,
    batches: usize,
    mut f: impl FnMut() -> Result<()>,
) -> Result<f64> {
    let t = Instant::now();
    f()?;
    let one = t.elapsed().as_secs_f64().max(1e-9);
    let n = ((batch_seconds / one).ceil() as usize).clamp(1, 1_000_000);
    let mut times = Vec::with_capacity(batches);
    for _ in 0..batches {
        let t = Instant::now();
        for _ in 0..n {
            f()?;
        }
        times.push(t.elapsed().as_secs_f64() / n as f64);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// Streaming copy bandwidth (bytes read plus written per second) over
/// 256 MiB buffers, best of five.
pub fn stream_bandwidth() -> f64 {
    let len = (256 << 20) / 8;
    let src: Vec<f64> = (0..len).map(|i| i as f64).collect();
    let mut dst = vec![0.0; len];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        dst.copy_from_slice(&src);
        best = best.min(t.elapsed().as_secs_f64());
        std::hint::black_box(&mut dst);
    }
    2.0 * (len * 8) as f64 / best
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(1e-300_f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max)
}

/// Builds, sets up and times one case; its JSON row.
fn measure(c: &Case, with_dp: bool, stream: f64) -> Result<serde_json::Value> {
    let before = rlsp::heap::live();
    let t = Instant::now();
    let problem = Problem::by_name(c.problem)?;
    let build = t.elapsed().as_secs_f64();
    let mdp = problem.mdp();
    let horizon = c.horizon.unwrap_or(problem.horizon);
    let initial = match c.start {
        Start::Known => problem.start.clone(),
        Start::Uniform => Initial::Uniform,
    };
    let t = Instant::now();
    let ip = InferenceProblem::new(
        mdp,
        problem.observed_state,
        &initial,
        horizon,
        1.0,
        Prior::None,
    )?;
    let setup = t.elapsed().as_secs_f64();
    let theta = problem.true_theta()?;
    let (timed, peak) = rlsp::heap::peak_during(|| {
        time(1.0, || {
            Ok(ip.log_likelihood_gradient(theta, GradientAlgorithm::Adjoint)?)
        })
    });
    let (adjoint_s, adjoint) = timed?;
    let peak = peak.saturating_sub(before);
    let dp_fits = horizon * mdp.n_states() * mdp.n_actions() <= MAX_POLICY_ENTRIES;
    let dp = if with_dp && c.dp && dp_fits {
        let (s, g) = time(0.0, || {
            Ok(ip.log_likelihood_gradient(theta, GradientAlgorithm::Dp)?)
        })?;
        Some((s, relative_difference(&g.gradient, &adjoint.gradient)))
    } else {
        None
    };
    let bytes = adjoint::bytes_touched(ip.active_mdp(), horizon);
    Ok(json!({
        "problem": c.problem,
        "start": match c.start { Start::Known => "known", Start::Uniform => "uniform" },
        "states": mdp.n_states(),
        "active_states": ip.n_active_states(),
        "actions": mdp.n_actions(),
        "features": mdp.n_features(),
        "feature_layout": format!("{:?}", mdp.features().layout()).to_lowercase(),
        "mdp_bytes": mdp.bytes(),
        "horizon": horizon,
        "build_seconds": build,
        "setup_seconds": setup,
        "adjoint_seconds": adjoint_s,
        "dp_seconds": dp.map(|d| d.0),
        "dp_relative_difference": dp.map(|d| d.1),
        "peak_heap_bytes": peak,
        "bytes_touched": bytes,
        "bandwidth_bytes_per_second": bytes / adjoint_s,
        "stream_fraction": bytes / adjoint_s / stream,
        "log_likelihood": adjoint.log_likelihood,
    }))
}

/// `rlsp bench`
pub fn bench(quick: bool, with_dp: bool, json_out: bool) -> Result<()> {
    let stream = stream_bandwidth();
    let threads = rayon::current_num_threads();
    let rows = (if quick { QUICK } else { CASES })
        .iter()
        .map(|c| measure(c, with_dp, stream))
        .collect::<Result<Vec<_>>>()?;
    if json_out {
        return crate::print_json(&json!({
            "threads": threads,
            "stream_bytes_per_second": stream,
            "rows": rows,
        }));
    }
    print_table(&rows, stream, threads);
    Ok(())
}

/// The text table of `rlsp bench`.
fn print_table(rows: &[serde_json::Value], stream: f64, threads: usize) {
    println!(
        "streaming copy: {:.1} GB/s; {threads} threads; theta = theta_true; times are medians",
        stream / 1e9
    );
    println!(
        "{:<22} {:<7} {:>9} {:>9} {:>2} {:>5} {:>5} {:>8} {:>10} {:>10} {:>8} {:>8} {:>7} {:>6}",
        "problem",
        "start",
        "|S|",
        "active",
        "A",
        "F",
        "H",
        "build s",
        "adjoint s",
        "dp s",
        "dp/adj",
        "peak MB",
        "GB/s",
        "stream"
    );
    for r in rows {
        let dp = r["dp_seconds"].as_f64();
        println!(
            "{:<22} {:<7} {:>9} {:>9} {:>2} {:>5} {:>5} {:>8.3} {:>10.5} {:>10} {:>8} {:>8.1} {:>7.2} {:>5.0}%",
            r["problem"].as_str().unwrap_or_default(),
            r["start"].as_str().unwrap_or_default(),
            r["states"].as_u64().unwrap_or_default(),
            r["active_states"].as_u64().unwrap_or_default(),
            r["actions"].as_u64().unwrap_or_default(),
            r["features"].as_u64().unwrap_or_default(),
            r["horizon"].as_u64().unwrap_or_default(),
            r["build_seconds"].as_f64().unwrap_or_default(),
            r["adjoint_seconds"].as_f64().unwrap_or_default(),
            dp.map_or("-".into(), |d| format!("{d:.4}")),
            dp.map_or("-".into(), |d| format!(
                "{:.0}x",
                d / r["adjoint_seconds"].as_f64().unwrap_or(1.0)
            )),
            r["peak_heap_bytes"].as_f64().unwrap_or_default() / 1e6,
            r["bandwidth_bytes_per_second"].as_f64().unwrap_or_default() / 1e9,
            100.0 * r["stream_fraction"].as_f64().unwrap_or_default(),
        );
    }
    if let Some(worst) = rows
        .iter()
        .filter_map(|r| r["dp_relative_difference"].as_f64())
        .reduce(f64::max)
    {
        println!("largest adjoint-vs-dp difference (relative to the largest entry): {worst:.1e}");
    }
}
