//! Every integration test of `rlsp-cli` in one binary: each file under
//! `tests/` is a module here, so the test build compiles and links one
//! executable instead of one per file (the suite builds in less time).

mod cli;
mod cli_ask;
mod cli_aup;
mod cli_combinations;
mod cli_docs;
mod cli_errors;
mod cli_explain;
mod cli_files;
mod cli_horizon_auto;
mod cli_joint;
mod cli_nuts;
mod cli_output;
mod cli_seeds;
mod cli_show;
mod cli_theta;
mod cli_warnings;
mod common;
