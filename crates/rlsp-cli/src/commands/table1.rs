//! `rlsp table1`: every problem scored by every method.

use super::*;

/// `rlsp table1`
pub fn table1(methods: Option<&str>, json: bool) -> Result<()> {
    let methods = rlsp::table1::methods_listed(methods.unwrap_or(rlsp::table1::DEFAULT_METHODS))?;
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
