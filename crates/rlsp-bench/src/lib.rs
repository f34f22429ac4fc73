//! Nothing but the benchmarks under `benches/`: run them with
//! `cargo bench -p rlsp-bench`.
