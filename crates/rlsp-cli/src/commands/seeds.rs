//! `--seeds`: one RLSP run per seed and the mean and spread over them, for
//! `infer` and `evaluate` (the README's advice to compare seeds, as a flag).

use super::*;

/// Most seeds one `--seeds` may list.
const MAX_SEEDS: usize = 1000;

/// The seeds of `--seeds`: `A-B` (inclusive, A <= B) or a comma-separated
/// list, distinct, at most [`MAX_SEEDS`].
pub fn parse_seeds(text: &str) -> Result<Vec<u64>> {
    let seed = |t: &str| parse::count("--seeds", t, u64::MAX as usize).map(|s| s as u64);
    let seeds: Vec<u64> = match text.trim().split_once('-') {
        Some((a, b)) if !a.trim().is_empty() => {
            let (a, b) = (seed(a)?, seed(b)?);
            if a > b {
                bail!("--seeds {text}: the range runs from {a} down to {b}; write {b}-{a}");
            }
            if b - a >= MAX_SEEDS as u64 {
                bail!("--seeds {text}: more than {MAX_SEEDS} seeds");
            }
            (a..=b).collect()
        }
        _ => text.split(',').map(seed).collect::<Result<_>>()?,
    };
    if seeds.len() > MAX_SEEDS {
        bail!("--seeds: {} seeds, more than {MAX_SEEDS}", seeds.len());
    }
    for (i, s) in seeds.iter().enumerate() {
        if seeds[..i].contains(s) {
            bail!("--seeds: seed {s} is listed twice");
        }
    }
    Ok(seeds)
}

/// `params` with its random start (gradient ascent) or chain (sampling)
/// seeded by `seed`.
pub fn with_seed(params: &RlspParams, seed: u64) -> RlspParams {
    RlspParams {
        inference: params.inference.with_seed(seed),
        ..params.clone()
    }
}

/// Mean and sample standard deviation (0 for one value).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// Per-feature mean and spread of thetas, `(means, stds)`.
pub fn theta_spread(thetas: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let f = thetas.first().map_or(0, Vec::len);
    (0..f)
        .map(|i| mean_std(&thetas.iter().map(|t| t[i]).collect::<Vec<_>>()))
        .unzip()
}

/// `rlsp infer --seeds`: each seed's theta_Alice, then the mean and spread.
pub fn infer_seeds(p: &Problem, params: &RlspParams, seeds: &[u64], json: bool) -> Result<()> {
    let mut runs = Vec::new();
    let mut thetas = Vec::new();
    for &seed in seeds {
        let run = with_seed(params, seed);
        let outcome = evaluation::infer(p, &run)?;
        let warnings = super::infer::inference_warnings(p, &run, &outcome);
        for w in &warnings {
            eprintln!("warning: seed {seed}: {w}");
        }
        runs.push(json!({"seed": seed, "theta": outcome.theta(), "warnings": warnings}));
        thetas.push(outcome.theta().to_vec());
    }
    let (mean, std) = theta_spread(&thetas);
    let names = p.mdp().feature_names();
    if json {
        return print_json(&json!({
            "problem": p.name,
            "seeds": seeds,
            "runs": runs,
            "mean": mean,
            "std": std,
            "feature_names": names,
            "settings": super::infer::settings_json(p, params),
        }));
    }
    println!("{}: theta_Alice for {} seeds", p.name, seeds.len());
    let mut header = format!("  {:<16}", "feature");
    for s in seeds {
        header += &format!(" {:>9}", format!("seed {s}"));
    }
    println!("{header} {:>9} {:>9}", "mean", "std");
    for (i, n) in names.iter().enumerate() {
        let mut line = format!("  {n:<16}");
        for t in &thetas {
            line += &format!(" {:>9.4}", t[i]);
        }
        println!("{line} {:>9.4} {:>9.4}", mean[i], std[i]);
    }
    Ok(())
}

/// `rlsp evaluate --method rlsp --seeds`: each seed's score, then the mean
/// and spread.
pub fn evaluate_seeds(
    p: &Problem,
    params: &RlspParams,
    seeds: &[u64],
    eval: &EvaluationParams,
    json: bool,
) -> Result<()> {
    let mut runs = Vec::new();
    let mut scores = Vec::new();
    for &seed in seeds {
        let e = evaluation::evaluate(p, &Method::Rlsp(with_seed(params, seed)), eval)?;
        let outcome = e.reward.inference.as_ref();
        let warnings = match outcome {
            Some(o) => super::infer::inference_warnings(p, &with_seed(params, seed), o),
            None => Vec::new(),
        };
        for w in &warnings {
            eprintln!("warning: seed {seed}: {w}");
        }
        runs.push(json!({
            "seed": seed,
            "score": e.score,
            "achieved": e.achieved,
            "best": e.best,
            "theta_alice": outcome.map(|o| o.theta()),
            "warnings": warnings,
        }));
        scores.push(e.score);
    }
    let (mean, std) = mean_std(&scores);
    if json {
        return print_json(&json!({
            "problem": p.name,
            "method": "rlsp",
            "seeds": seeds,
            "runs": runs,
            "mean_score": mean,
            "std_score": std,
            "feature_names": p.mdp().feature_names(),
            "settings": super::infer::settings_json(p, params),
        }));
    }
    println!("{}, method rlsp: score for {} seeds", p.name, seeds.len());
    for (s, score) in seeds.iter().zip(&scores) {
        println!("  seed {s:>4}  {score:.3}");
    }
    println!("  mean {mean:.3}, std {std:.3}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_lists() {
        assert_eq!(parse_seeds("0-4").unwrap(), vec![0, 1, 2, 3, 4]);
        assert_eq!(parse_seeds("3,1,7").unwrap(), vec![3, 1, 7]);
        assert_eq!(parse_seeds("5").unwrap(), vec![5]);
        assert!(parse_seeds("4-0")
            .unwrap_err()
            .to_string()
            .contains("write 0-4"));
        assert!(parse_seeds("1,1")
            .unwrap_err()
            .to_string()
            .contains("listed twice"));
        assert!(parse_seeds("0-5000")
            .unwrap_err()
            .to_string()
            .contains("more than 1000"));
        assert!(parse_seeds("-3").is_err());
        let huge = parse_seeds("0-18446744073709551615")
            .unwrap_err()
            .to_string();
        assert!(huge.contains("more than 1000 seeds"), "{huge}");
        assert!(parse_seeds("a-b").is_err());
        assert_eq!(mean_std(&[1.0, 3.0]), (2.0, 2f64.sqrt()));
    }
}
