//! The frame-task experiment: theta_frame's consistency as people are
//! added.

use rlsp_lab::experiments::frame_task::{consistency, mean_errors};
use rlsp_lab::experiments::Scale;

#[test]
fn theta_frame_gets_closer_to_the_truth_as_people_are_added() {
    let rows = consistency(&[1, 4, 16], Scale::Published).unwrap();
    let means = mean_errors(&rows);
    eprintln!(
        "{means:?} {:?}",
        rows.iter().map(|r| r.converged).collect::<Vec<_>>()
    );
    assert!(
        means[1].1 < means[0].1 && means[2].1 < means[1].1,
        "{means:?}"
    );
}
