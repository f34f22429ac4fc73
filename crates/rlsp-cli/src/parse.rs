//! Parsing of numeric flags into validated values, with one-line errors.

use anyhow::{bail, Context, Result};

/// A finite floating-point flag value.
pub fn finite(flag: &str, text: &str) -> Result<f64> {
    if text.trim().is_empty() {
        bail!("{flag} is empty; give a number");
    }
    let value: f64 = text
        .trim()
        .parse()
        .ok()
        .with_context(|| format!("{flag} expects a number, got `{text}`"))?;
    if !value.is_finite() {
        bail!("{flag} must be a finite number, got `{text}`");
    }
    Ok(value)
}

/// A non-negative integer flag value no larger than `max`.
pub fn count(flag: &str, text: &str, max: usize) -> Result<usize> {
    let t = text.trim();
    if t.is_empty() {
        bail!("{flag} is empty; give a whole number");
    }
    if t.starts_with('-') {
        bail!("{flag} must be a non-negative whole number, got `{text}`");
    }
    let value: usize = t
        .parse()
        .ok()
        .with_context(|| format!("{flag} expects a whole number, got `{text}`"))?;
    if value > max {
        bail!("{flag} must be at most {max}, got {value}");
    }
    Ok(value)
}

/// The robot temperatures of `--robot-temperature`: one value, a
/// comma-separated list, or `sweep` for `sweep` (each at least 0, finite).
pub fn temperatures(flag: &str, text: &str, sweep: &[f64]) -> Result<Vec<f64>> {
    if text.trim() == "sweep" {
        return Ok(sweep.to_vec());
    }
    text.split(',')
        .map(|t| {
            if t.trim().is_empty() {
                bail!("{flag} expects a number, got an empty entry in `{text}`");
            }
            let value = finite(flag, t)?;
            if value < 0.0 {
                bail!("{flag} must be at least 0 (0 is hard planning), got {value}");
            }
            Ok(value)
        })
        .collect()
}

/// A theta as `--theta` takes it: one value per feature, name=value
/// pairs (unnamed features 0), `true` or `spec` ([`rlsp::theta::parse_theta`]).
pub fn theta(text: &str, problem: &rlsp::Problem) -> Result<Vec<f64>> {
    rlsp::theta::parse_theta(text, problem).map_err(|e| anyhow::anyhow!("--theta {e}"))
}

/// A reward per state from `path`: a JSON array, or numbers separated by
/// commas, spaces or newlines; `n` of them.
pub fn state_reward_file(path: &std::path::Path, n: usize) -> Result<Vec<f64>> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--reward-file {shown}: cannot be read"))?;
    let values: Vec<f64> = if text.trim_start().starts_with('[') {
        serde_json::from_str(&text)
            .with_context(|| format!("--reward-file {shown}: not a JSON array of numbers"))?
    } else {
        text.split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .enumerate()
            .map(|(i, t)| {
                t.parse::<f64>().map_err(|_| {
                    anyhow::anyhow!("--reward-file {shown}: entry {i} `{t}` is not a number")
                })
            })
            .collect::<Result<_>>()?
    };
    if values.len() != n {
        bail!(
            "--reward-file {shown} has {} numbers; the problem has {n} states (one reward per state)",
            values.len()
        );
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        bail!(
            "--reward-file {shown}: entry {i} is {}; every reward must be finite",
            values[i]
        );
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(finite("--lr", "0.5").unwrap(), 0.5);
        assert!(finite("--lr", "abc")
            .unwrap_err()
            .to_string()
            .contains("expects a number"));
        assert!(finite("--lr", "inf")
            .unwrap_err()
            .to_string()
            .contains("finite"));
        assert!(finite("--lr", "NaN").is_err());
        assert_eq!(count("--steps", "50", 100).unwrap(), 50);
        assert!(count("--steps", "-1", 100)
            .unwrap_err()
            .to_string()
            .contains("non-negative"));
        assert!(count("--steps", "101", 100)
            .unwrap_err()
            .to_string()
            .contains("at most 100"));
        assert!(count("--steps", "1.5", 100).is_err());
    }

    #[test]
    fn temperature_lists() {
        let sweep = [0.0, 0.1];
        assert_eq!(temperatures("--t", "sweep", &sweep).unwrap(), sweep);
        assert_eq!(temperatures("--t", "0.5", &sweep).unwrap(), [0.5]);
        assert_eq!(
            temperatures("--t", "0, 1,5", &sweep).unwrap(),
            [0.0, 1.0, 5.0]
        );
        assert!(temperatures("--t", "-1", &sweep)
            .unwrap_err()
            .to_string()
            .contains("at least 0"));
        assert!(temperatures("--t", "1,inf", &sweep).is_err());
        assert!(temperatures("--t", "1,,2", &sweep).is_err());
    }
}
