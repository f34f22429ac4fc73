//! No code: see Cargo.toml. Depended on by `rlsp-cli` and `rlsp-py` so that
//! both builds turn on the same features of the crates they share.
