//! `rlsp-lab bench` (what `rlsp bench` runs): its tables, by subcommand
//! and by the older flags.

use crate::reproduce::{json, lab};

#[test]
fn bench_prints_its_table() {
    let v = json(&["bench", "--quick", "--json"]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        assert!(r["adjoint_seconds"].as_f64().unwrap() > 0.0);
        assert!(r["dp_relative_difference"].as_f64().unwrap() < 1e-8, "{r}");
        assert!(r["peak_heap_bytes"].as_u64().unwrap() > 0);
    }
    assert!(v["stream_bytes_per_second"].as_f64().unwrap() > 1e8);
}

#[test]
fn the_subcommands_and_the_older_flags_run_the_same_measurement() {
    let by_flag = json(&["bench", "--no-dp", "--quick", "--json"]);
    let by_name = json(&["bench", "gradient", "--no-dp", "--quick", "--json"]);
    let cases = |v: &serde_json::Value| -> Vec<String> {
        v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["problem"].to_string())
            .collect()
    };
    assert_eq!(cases(&by_flag), cases(&by_name));
    // --no-dp reaches the measurement under either spelling.
    for v in [&by_flag, &by_name] {
        let rows = v["rows"].as_array().unwrap();
        assert!(rows.iter().all(|r| r["dp_seconds"].is_null()), "{v}");
    }
    let out = lab(&["bench", "samplers", "--quick"]);
    assert_eq!(out.status.code(), Some(2), "--quick belongs to gradient");
    let out = lab(&["bench", "--scaling", "--quick"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "the older flags exclude each other as before"
    );
}
