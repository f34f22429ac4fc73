//! `rlsp explain`: why RLSP inferred what it did. Alice's likely pasts
//! (their feature counts against her policy's from the same starts, the
//! single most likely past, the posterior over her start) and the evidence
//! for every horizon, all from the library's exact passes.

use super::infer::{diverged, inference_warnings, rlsp_params, warn};
use super::trajectory::action_label;
use super::*;
use crate::ExplainFlags;
use rlsp::options::RlspOptions;
use rlsp::Opt;

/// `rlsp explain`
pub fn explain(arg: &ProblemArg, e: &ExplainFlags, args: &InferArgs, json: bool) -> Result<()> {
    let opts = crate::options::rlsp_options(args, e.inference, None)?;
    check_explain_flags(e, &opts).map_err(|err| crate::options::seeds_error(err, args))?;
    let p = &load(arg)?;
    let params = rlsp_params(p, &opts, 1.0, args)?;
    let h = params.horizon.unwrap_or(p.horizon);
    let top = match e.top.as_deref() {
        Some(t) => rlsp::options::schema::parse_count(Opt::Top, t)?,
        None => rlsp::options::TOP,
    };
    let max_horizon = match e.max_horizon.as_deref() {
        Some(m) => rlsp::options::schema::parse_count(Opt::MaxHorizon, m)?,
        None => (2 * h).max(h + 5).min(MAX_HORIZON),
    };
    if max_horizon < h {
        bail!("--max-horizon {max_horizon} is below the horizon {h}; the evidence curve must include it");
    }
    let (theta, warnings) = match e.theta.as_deref() {
        Some(text) => (parse::theta(text, p)?, Vec::new()),
        None => {
            let outcome = evaluation::infer(p, &params).map_err(|err| diverged(err, args))?;
            let w = inference_warnings(p, &params, &outcome);
            warn(&w);
            (outcome.theta().to_vec(), w)
        }
    };
    let ip = evaluation::posterior(p, &params)?;
    let grad = ip
        .log_likelihood_gradient(&theta, rlsp::inference::GradientAlgorithm::Adjoint)
        .context("explaining theta")?;
    // One backward pass serves the counts, the most likely past and the
    // marginals.
    let alice = ip.past(&theta)?;
    let log_likelihood = alice.log_likelihood();
    let counts = alice.feature_counts()?;
    let past = alice.most_likely_past()?;
    let marginals = alice.marginals();
    let evidence = ip.horizon_evidence(&theta, max_horizon)?;
    let starts = marginals.most_likely(0, top);
    let explained = Explained {
        start: params.initial.clone().unwrap_or_else(|| p.start.clone()),
        settings: super::infer::settings_json(p, &params),
        theta: &theta,
        h,
        log_likelihood,
        gradient: &grad.gradient,
        counts: &counts,
        past: &past,
        starts: &starts,
        evidence: &evidence,
    };
    let figure = match &e.out {
        Some(dir) => Some(figure(dir, p, &marginals, &past.states, &evidence, h)?),
        None => None,
    };
    if json {
        let mut out = explained.json(p, &warnings);
        out["figure"] = json!(figure);
        return print_json(&out);
    }
    explained.print(p);
    if let Some(f) = figure {
        println!(
            "
figure: {f} (and .svg)"
        );
    }
    Ok(())
}

/// Writes `explain.svg` and `explain.png` under `dir`; returns the PNG's
/// path.
fn figure(
    dir: &std::path::Path,
    problem: &Problem,
    marginals: &rlsp::inference::Marginals,
    past: &[usize],
    evidence: &[f64],
    horizon: usize,
) -> Result<String> {
    let figure = rlsp_figures::explain::write(
        dir,
        &rlsp_figures::explain::Explanation {
            problem,
            marginals,
            past,
            evidence,
            horizon,
        },
    )?;
    Ok(dir.join(&figure.png).display().to_string())
}

/// Refuses the inference's options with `--theta`, which is explained as
/// given (Alice's start, horizon and temperature still apply); without it
/// the library's rules apply when the options are resolved.
fn check_explain_flags(e: &ExplainFlags, opts: &RlspOptions) -> rlsp::Result<()> {
    let keep = [Opt::Start, Opt::Horizon, Opt::Temperature];
    match opts.given().into_iter().find(|o| !keep.contains(o)) {
        Some(o) if e.theta.is_some() => Err(rlsp::options::not_applicable(
            o,
            Opt::Theta,
            "",
            "an inference (the given reward is explained)",
        )
        .into()),
        _ => Ok(()),
    }
}

/// Everything `explain` reports.
struct Explained<'a> {
    start: rlsp::Initial,
    settings: serde_json::Value,
    theta: &'a [f64],
    h: usize,
    log_likelihood: f64,
    gradient: &'a [f64],
    counts: &'a rlsp::inference::FeatureCounts,
    past: &'a rlsp::inference::MostLikelyPast,
    starts: &'a [(usize, f64)],
    evidence: &'a [f64],
}

impl Explained<'_> {
    /// The horizon with the largest evidence (the smaller on ties).
    fn best_horizon(&self) -> Option<usize> {
        (0..self.evidence.len())
            .filter(|&k| self.evidence[k].is_finite())
            .fold(None, |best: Option<usize>, k| match best {
                Some(b) if self.evidence[b] >= self.evidence[k] => best,
                _ => Some(k),
            })
    }

    fn json(&self, p: &Problem, warnings: &[String]) -> serde_json::Value {
        let actions = p.world.action_names();
        json!({
            "problem": p.name,
            "theta": self.theta,
            "feature_names": p.mdp().feature_names(),
            "horizon": self.h,
            "log_likelihood": self.log_likelihood,
            // The start used, if it is one known state (null for a uniform
            // or other distribution).
            "initial_state": match &self.start {
                rlsp::Initial::Known(s) => Some(*s),
                _ => None,
            },
            "observed_state": p.observed_state,
            "past_feature_counts": self.counts.past,
            "free_feature_counts": self.counts.free,
            "stochastic_correction": self.counts.correction,
            "gradient": self.gradient,
            "most_likely_past": {
                "states": self.past.states,
                "actions": self.past.actions.iter().map(|&a| actions[a].as_str()).collect::<Vec<_>>(),
                "log_probability": self.past.log_probability,
            },
            "start_posterior": self.starts.iter().map(|&(s, q)| json!({"state": s, "probability": q})).collect::<Vec<_>>(),
            "horizon_evidence": self.evidence.iter().enumerate().map(|(k, &e)| {
                json!({"horizon": k, "log_likelihood": e.is_finite().then_some(e)})
            }).collect::<Vec<_>>(),
            "best_horizon": self.best_horizon(),
            "settings": &self.settings,
            "warnings": warnings,
        })
    }

    fn print(&self, p: &Problem) {
        let names = p.mdp().feature_names();
        println!(
            "{}, H_A = {}: log p(s_0 | theta) = {:.6}",
            p.name, self.h, self.log_likelihood
        );
        println!("\nwhat Alice's likely pasts did, against her policy from the same starts:");
        println!(
            "  {:<16} {:>9} {:>9} {:>10} {:>9} {:>9}",
            "feature", "past", "free", "correction", "gradient", "theta"
        );
        for (i, n) in names.iter().enumerate() {
            println!(
                "  {n:<16} {:>9.4} {:>9.4} {:>10.4} {:>9.4} {:>9.4}",
                unsigned_zero(self.counts.past[i]),
                unsigned_zero(self.counts.free[i]),
                unsigned_zero(self.counts.correction[i]),
                unsigned_zero(self.gradient[i]),
                unsigned_zero(self.theta[i])
            );
        }
        println!("(gradient = (past - free + correction) / temperature)");
        println!(
            "\nthe most likely past (joint log probability {:.4}, not conditioned on s_0):\n",
            self.past.log_probability
        );
        let blocks: Vec<String> = self
            .past
            .states
            .iter()
            .enumerate()
            .map(|(t, &s)| {
                let action = || {
                    let states = &self.past.states;
                    action_label(p, self.past.actions[t - 1], states[t - 1], states[t])
                };
                let label = match t {
                    0 if self.h == 0 => "t=0 s_0".to_string(),
                    0 => format!("t=-{} start", self.h),
                    _ if t == self.h => format!("t=0 s_0: {}", action()),
                    _ => format!("t=-{} {}", self.h - t, action()),
                };
                format!("{label}\n{}", draw(p, s))
            })
            .collect();
        print!("{}", side_by_side(&blocks, 5));
        println!("where Alice most likely started:");
        for &(s, q) in self.starts {
            println!("  state {s:>7}  probability {q:.4}");
        }
        println!("\nevidence log p(s_0 | theta, H) by Alice's horizon H:");
        let best = self.best_horizon();
        for (k, e) in self.evidence.iter().enumerate() {
            let mark = match (Some(k) == best, k == self.h) {
                (true, true) => "  <- largest, and the horizon used",
                (true, false) => "  <- largest",
                (false, true) => "  <- the horizon used",
                (false, false) => "",
            };
            if e.is_finite() {
                println!("  H = {k:>4}  {e:>12.4}{mark}");
            } else {
                println!("  H = {k:>4}  {:>12}{mark}", "unreachable");
            }
        }
    }
}

/// `x` as printed to four decimals, with a value that rounds to zero
/// printed as 0.0000 rather than -0.0000.
fn unsigned_zero(x: f64) -> f64 {
    if (x * 1e4).round() == 0.0 {
        0.0
    } else {
        x
    }
}
