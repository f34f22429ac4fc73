//! theta_spec and theta_true by feature name: every unnamed weight is zero,
//! unknown names get the nearest valid one suggested.

use super::at;
use super::error::{nearest, Located};
use std::collections::BTreeMap;
use toml::Spanned;

/// A theta as written: feature name to weight, with their places.
pub type Theta = BTreeMap<Spanned<String>, Spanned<f64>>;

/// Every name a theta may use, with its feature index: the feature names,
/// `goal:N` and `goal:NAME` for each goal.
pub(crate) fn aliases(names: &[String], goal_names: &[String]) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = names.iter().cloned().zip(0..).collect();
    let goals: Vec<usize> = (0..names.len())
        .filter(|&i| names[i].starts_with("at_goal"))
        .collect();
    for (g, &i) in goals.iter().enumerate() {
        out.push((format!("goal:{g}"), i));
        if let Some(n) = goal_names.get(g) {
            out.push((format!("goal:{n}"), i));
        }
    }
    out
}

pub(crate) fn theta_vector(
    text: &str,
    what: &str,
    theta: Option<&Theta>,
    aliases: &[(String, usize)],
    n: usize,
) -> Result<Vec<f64>, Located> {
    let mut out = vec![0.0; n];
    let Some(theta) = theta else { return Ok(out) };
    let mut entries: Vec<_> = theta.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    let mut set: Vec<Option<&str>> = vec![None; n];
    for (key, value) in entries {
        let name = key.get_ref();
        let Some(&(_, i)) = aliases.iter().find(|(a, _)| a == name) else {
            let valid: Vec<String> = aliases.iter().map(|(a, _)| a.clone()).collect();
            let hint =
                nearest(name, &valid).map_or(String::new(), |v| format!(" (did you mean `{v}`?)"));
            return Err(Located::new(
                at(text, key.span()),
                format!(
                    "unknown feature `{name}` in {what}{hint}; valid names: {}",
                    valid.join(", ")
                ),
            ));
        };
        if let Some(prev) = set[i] {
            return Err(Located::new(
                at(text, key.span()),
                format!("`{name}` in {what} names the same feature as `{prev}`"),
            ));
        }
        set[i] = Some(name);
        let v = *value.get_ref();
        if !v.is_finite() {
            return Err(Located::new(
                at(text, value.span()),
                format!("{what} weight of `{name}` must be a finite number, got {v}"),
            ));
        }
        out[i] = v;
    }
    Ok(out)
}
