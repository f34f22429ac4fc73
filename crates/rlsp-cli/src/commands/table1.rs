//! `rlsp table1`: every problem scored by every method.

use super::*;
use rlsp::evaluation::METHOD_NAMES;

/// The methods of `--methods`: known names, no repeats, put in the order of
/// [`METHOD_NAMES`].
pub fn table1_methods(flag: &str, list: &str) -> Result<Vec<Method>> {
    let mut chosen = [false; METHOD_NAMES.len()];
    for name in list.split(',').map(str::trim) {
        let Some(i) = METHOD_NAMES.iter().position(|&m| m == name) else {
            bail!(
                "{flag}: unknown method `{name}`; give a comma-separated subset of {}",
                METHOD_NAMES.join(",")
            );
        };
        if chosen[i] {
            bail!("{flag}: `{name}` is listed twice");
        }
        chosen[i] = true;
    }
    Ok(METHOD_NAMES
        .iter()
        .zip(chosen)
        .filter(|(_, c)| *c)
        .filter_map(|(name, _)| Method::by_name(name))
        .collect())
}

/// `rlsp table1`
pub fn table1(methods: &str, json: bool) -> Result<()> {
    let methods = table1_methods("--methods", methods)?;
    let cells = rlsp::table1::table1_of(&methods)?;
    if json {
        let rows: Vec<_> = cells
            .iter()
            .map(|c| json!({"problem": c.problem, "method": c.method, "score": c.score}))
            .collect();
        return print_json(&json!({ "rows": rows }));
    }
    let names: Vec<&str> = methods.iter().map(Method::name).collect();
    // A column is one wider than its name, at least 7 (spec's 9 kept from
    // the four-method table the command has always printed).
    let width = |m: &str| match m {
        "spec" => 9,
        _ => m.len().max(6) + 1,
    };
    let mut header = format!("{:<16}", "problem");
    for m in &names {
        header += &format!(" {:>w$}", m, w = width(m));
    }
    println!("{}", header.trim_end());
    for name in rlsp::PROBLEM_NAMES {
        let mut line = format!("{name:<16}");
        for m in &names {
            let score = cells
                .iter()
                .find(|c| c.problem == name && c.method == *m)
                .map_or(f64::NAN, |c| c.score);
            line += &format!(" {:>w$.3}", score, w = width(m));
        }
        println!("{line}");
    }
    Ok(())
}
