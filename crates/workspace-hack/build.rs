//! Empty: cargo reads build-dependencies (here, the proc-macro side's syn
//! features) only of a package that has a build script.
fn main() {}
