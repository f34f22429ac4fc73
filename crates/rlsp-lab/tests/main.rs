//! Every integration test of `rlsp-lab` in one binary: each file under
//! `tests/` is a module here.

mod bench;
mod claims;
mod frame_task;
mod published;
mod reproduce;
