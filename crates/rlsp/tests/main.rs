//! Every integration test of `rlsp` in one binary: each file under
//! `tests/` is a module here, so the test build compiles and links one
//! executable instead of one per file (the suite builds in less time).

mod bad_input;
mod counts;
mod evidence;
mod features;
mod gradient;
mod horizon_choice;
mod joint;
mod layers;
mod long_horizon;
mod nuts;
mod past;
mod penalties;
mod planning_values;
mod progress;
mod properties;
mod sampling;
mod scale;
mod seeded;
mod soft_evaluation;
mod table1;
