//! Soft value iteration per state-action pair and step, at `rlsp bench
//! scaling`'s base size (|S| 4096, H 20, |A| 4, F 8, up to 3 successors
//! within a band of 8 states), the best of seven batches of 40 calls at
//! each temperature. A plain program, not criterion, so that two builds
//! (two commits) can be run alternately in one session:
//!
//! ```sh
//! cargo build --release -p rlsp-bench --example soft_planning
//! RAYON_NUM_THREADS=1 ./target/release/examples/soft_planning
//! ```

use rlsp::planning::{value_iteration, Reward};
use std::time::Instant;

fn main() {
    let (n, h, na, f) = (4096, 20, 4, 8);
    let mdp = rlsp::testing::random_mdp_within(n as u64 ^ 0x5ca1e, n, na, f, 3, 8);
    let theta: Vec<f64> = (0..f).map(|i| ((i % 5) as f64 - 2.0) / 4.0).collect();
    let r = mdp.reward(&theta).expect("theta has F entries");
    for tau in [1.0, 0.1, 0.0] {
        let mut best = f64::INFINITY;
        for _ in 0..7 {
            let t = Instant::now();
            for _ in 0..40 {
                let policy = value_iteration(&mdp, Reward::Stationary(&r), h, tau);
                std::hint::black_box(policy.expect("the base size plans"));
            }
            best = best.min(t.elapsed().as_secs_f64() / 40.0);
        }
        let per_pair_step = best * 1e9 / (n * na * h) as f64;
        println!(
            "temperature {tau}: {:.3} ms per call, {per_pair_step:.2} ns per pair and step",
            best * 1e3
        );
    }
}
