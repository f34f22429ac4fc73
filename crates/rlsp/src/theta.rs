//! Rewards as people write them: one weight per feature in order
//! (`-1,0,1,0`), weights by feature name with the rest 0
//! (`broken_vases=-1,at_goal(0,1)=1`), or the problem's own `true` or
//! `spec`.

use crate::error::{CoreError, Result, RlspError};
use crate::problem::Problem;
use crate::problem_file::error::{edit_distance, nearest};

/// theta_Alice as `--theta-file` and `theta_alice=` take it: the path of a
/// saved inference (the JSON of `rlsp infer --json`, or of `rlsp evaluate
/// --method rlsp --json`), or weights by feature name (`broken_vases=-1`,
/// the rest 0) or one per feature, as [`parse_theta`] reads them.
///
/// # Errors
/// [`CoreError::BadOption`] on [`crate::Opt::ThetaAlice`]: a file that
/// cannot be read or is not such JSON, one written for another problem or
/// other features, or text that is neither a file nor a theta.
pub fn theta_alice(given: &str, problem: &Problem) -> Result<Vec<f64>> {
    let path = std::path::Path::new(given.trim());
    if path.is_file() {
        return saved_theta(path, problem);
    }
    // A name that reads as a path (`runs/lr=0.1.json`) is a missing file,
    // not weights.
    let looks_a_path = given.contains(std::path::MAIN_SEPARATOR)
        || given.contains('/')
        || given.trim_end().ends_with(".json");
    let looks_written =
        given.contains('=') || given.contains(',') || given.trim().parse::<f64>().is_ok();
    if looks_a_path || !looks_written {
        return Err(said(format!(
            "{given}: no such file; give the JSON of `rlsp infer --json`, or weights by feature name (name=value pairs)"
        )));
    }
    parse_theta(given, problem).map_err(|e| match e {
        RlspError::BadTheta { reason } => said(reason),
        other => other,
    })
}

/// A [`CoreError::BadOption`] on theta_Alice, in `what`'s words.
fn said(what: String) -> RlspError {
    CoreError::BadOption {
        option: crate::Opt::ThetaAlice,
        problem: crate::OptionProblem::Said { what },
    }
    .into()
}

/// theta_Alice from a saved inference at `path` (see [`theta_alice`]).
fn saved_theta(path: &std::path::Path, p: &Problem) -> Result<Vec<f64>> {
    let shown = path.display();
    let bad = |reason: String| said(format!("{shown}{reason}"));
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!(": {e}")))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|_| bad(" is not JSON (write it with `rlsp infer ... --json`)".into()))?;
    if let Some(written) = value["problem"].as_str() {
        if written != p.name {
            return Err(bad(format!(
                " was written for {written}, not {}; score it on {written}",
                p.name
            )));
        }
    }
    let names = p.mdp().feature_names();
    let saved: Option<Vec<String>> = serde_json::from_value(value["feature_names"].clone()).ok();
    match saved {
        None => {
            return Err(bad(
                " has no `feature_names` list; write it with `rlsp infer ... --json`".into(),
            ))
        }
        Some(saved) if saved != names => {
            return Err(bad(format!(
                " is for the features ({}) but {} has ({})",
                saved.join(", "),
                p.name,
                names.join(", ")
            )))
        }
        Some(_) => {}
    }
    // `evaluate` writes the robot's theta as `theta` and RLSP's answer as
    // `theta_alice`; `infer` writes its answer as `theta`.
    let field = match value.get("theta_alice") {
        None => "theta",
        Some(v) if v.is_array() => "theta_alice",
        Some(_) => {
            return Err(bad(format!(
                " has no theta_Alice (it is the output of `evaluate --method {}`, not of RLSP); write it with `rlsp infer ... --json`",
                value["method"].as_str().unwrap_or("?")
            )))
        }
    };
    let theta: Vec<f64> = serde_json::from_value(value[field].clone())
        .map_err(|_| bad(" has no theta (a list of numbers under \"theta\")".into()))?;
    p.mdp().check_theta(&theta)?;
    Ok(theta)
}

/// theta from its written form (see the module docs) for `problem`.
///
/// Commas inside parentheses belong to a feature name (`at_goal(0,1)`), so
/// entries are split on the commas outside them.
///
/// # Errors
/// [`RlspError::BadTheta`] naming what is wrong: an empty text, a wrong
/// number of positional values, an unknown feature name (with the closest
/// name), a name given twice, a value that is not a finite number, and
/// `true` for a problem without theta_true.
///
/// # Examples
/// ```
/// let p = rlsp::Problem::by_name("room/default").unwrap();
/// let t = rlsp::theta::parse_theta("broken_vases=-1, at_goal(0,1)=1", &p).unwrap();
/// assert_eq!(t, vec![-1.0, 0.0, 1.0, 0.0]);
/// assert_eq!(rlsp::theta::parse_theta("spec", &p).unwrap(), p.theta_spec);
/// ```
pub fn parse_theta(text: &str, problem: &Problem) -> Result<Vec<f64>> {
    let names = problem.mdp().feature_names();
    let bad = |reason: String| RlspError::BadTheta { reason };
    match text.trim() {
        "" => {
            return Err(bad(format!(
                "is empty; give one comma-separated value per feature ({}), e.g. {}, or name=value pairs, `true` or `spec`",
                names.join(", "),
                vec!["0"; names.len()].join(",")
            )))
        }
        "spec" => return Ok(problem.theta_spec.clone()),
        "true" => {
            return problem.theta_true.clone().ok_or_else(|| {
                bad(format!(
                    "`true`: problem `{}` has no true reward theta_true",
                    problem.name
                ))
            })
        }
        _ => {}
    }
    let parts = split_entries(text);
    if parts.iter().any(|p| p.contains('=')) {
        by_name(&parts, names)
    } else {
        positional(&parts, names)
    }
}

/// The comma-separated entries of `text`, commas inside parentheses kept.
fn split_entries(text: &str) -> Vec<&str> {
    let (mut parts, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (i, c) in text.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(text[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(text[start..].trim());
    parts
}

fn number(text: &str, name: &str) -> Result<f64> {
    let v: f64 = text.trim().parse().map_err(|_| RlspError::BadTheta {
        reason: format!("value for feature `{name}` is not a number: `{text}`"),
    })?;
    if !v.is_finite() {
        return Err(RlspError::BadTheta {
            reason: format!("value for feature `{name}` must be finite, got `{text}`"),
        });
    }
    Ok(v)
}

fn positional(parts: &[&str], names: &[String]) -> Result<Vec<f64>> {
    if let Some(i) = parts.iter().position(|p| p.is_empty()) {
        return Err(RlspError::BadTheta {
            reason: format!(
                "has an empty entry at position {}; give one value per feature",
                i + 1
            ),
        });
    }
    // With the wrong count, text that is no number at all ("hello") is
    // reported as such, not as a count of values (with the right count,
    // `number` names the feature).
    let not_a_number = parts
        .iter()
        .enumerate()
        .find(|(_, p)| p.trim().parse::<f64>().is_err());
    if let (true, Some((i, p))) = (parts.len() != names.len(), not_a_number) {
        return Err(RlspError::BadTheta {
            reason: format!(
                "entry {} `{p}` is not a number; give one comma-separated value per feature ({}), name=value pairs, `true` or `spec`",
                i + 1,
                names.join(", ")
            ),
        });
    }
    if parts.len() != names.len() {
        return Err(RlspError::BadTheta {
            reason: format!(
                "has {} values but the problem has {} features ({}); give one value per feature, or name=value pairs",
                parts.len(),
                names.len(),
                names.join(", ")
            ),
        });
    }
    parts.iter().zip(names).map(|(p, n)| number(p, n)).collect()
}

fn by_name(parts: &[&str], names: &[String]) -> Result<Vec<f64>> {
    let mut theta = vec![0.0; names.len()];
    let mut seen = vec![false; names.len()];
    for part in parts {
        let Some((name, value)) = part.rsplit_once('=') else {
            return Err(RlspError::BadTheta {
                reason: format!(
                    "`{part}` is not name=value (do not mix positional values with name=value pairs)"
                ),
            });
        };
        let name = name.trim();
        let Some(i) = names.iter().position(|n| n == name) else {
            return Err(RlspError::BadTheta {
                reason: format!(
                    "`{name}` is not a feature{}; the features are {}",
                    closest(name, names)
                        .map_or(String::new(), |c| format!(" (did you mean `{c}`?)")),
                    names.join(", ")
                ),
            });
        };
        if seen[i] {
            return Err(RlspError::BadTheta {
                reason: format!("feature `{name}` is given twice"),
            });
        }
        seen[i] = true;
        theta[i] = number(value, name)?;
    }
    Ok(theta)
}

/// The name closest to `name` by edit distance, if it is close (at most a
/// third of its length).
pub(crate) fn closest<'a>(name: &str, names: &'a [String]) -> Option<&'a str> {
    nearest(name, names)
        .filter(|n| edit_distance(name, n) <= name.chars().count().div_ceil(3).max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> Problem {
        Problem::by_name("room/default").unwrap()
    }

    #[test]
    fn every_written_form() {
        let p = room();
        assert_eq!(
            parse_theta("1,-2.5,0,3", &p).unwrap(),
            vec![1.0, -2.5, 0.0, 3.0]
        );
        assert_eq!(
            parse_theta("at_goal(2,0)=2,broken_vases=-1", &p).unwrap(),
            vec![-1.0, 0.0, 0.0, 2.0]
        );
        assert_eq!(
            parse_theta(" true ", &p).unwrap(),
            p.theta_true.clone().unwrap()
        );
        assert_eq!(parse_theta("spec", &p).unwrap(), p.theta_spec);
    }

    #[test]
    fn mistakes_say_what_is_wrong() {
        let p = room();
        let err = |t: &str| parse_theta(t, &p).unwrap_err().to_string();
        assert!(err("").contains("is empty"), "{}", err(""));
        assert!(err("1,2").contains("has 2 values but the problem has 4 features"));
        assert!(
            err("broken_vase=-1").contains("did you mean `broken_vases`?"),
            "{}",
            err("broken_vase=-1")
        );
        assert!(err("walls=1").contains("`walls` is not a feature; the features are"));
        assert!(err("broken_vases=1,broken_vases=2").contains("given twice"));
        assert!(err("broken_vases=x").contains("not a number: `x`"));
        assert!(err("broken_vases=inf").contains("must be finite"));
        assert!(err("broken_vases=1,2").contains("`2` is not name=value"));
        assert!(
            err(",,,").contains("has an empty entry at position 1"),
            "{}",
            err(",,,")
        );
        assert!(err("1,,2,3").contains("empty entry at position 2"));
        let mut no_truth = room();
        no_truth.theta_true = None;
        assert!(parse_theta("true", &no_truth)
            .unwrap_err()
            .to_string()
            .contains("has no true reward"));
    }

    #[test]
    fn near_names() {
        let names = vec!["broken_vases".to_string(), "on_carpet".to_string()];
        assert_eq!(closest("on_carpt", &names), Some("on_carpet"));
        assert_eq!(closest("zzz", &names), None);
    }
}
