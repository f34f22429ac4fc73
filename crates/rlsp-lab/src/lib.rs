//! The rlsp lab: what reproduces and measures the library rather than
//! being it. The paper's experiments as data ([`experiments`]: cells,
//! records, the claims checked against them, the published scores),
//! `reproduce` (CSVs, figures and reports of each experiment), the
//! benchmarks and the cost model (`bench`). The `rlsp` command line
//! dispatches its `reproduce` and `bench` commands here ([`cli`]); the
//! library `rlsp` and its core know nothing of this crate.

pub mod bench;
pub mod cli;
pub mod experiments;
pub mod reproduce;

/// Prints `value` as pretty JSON on standard output.
pub(crate) fn print_json(value: &serde_json::Value) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
