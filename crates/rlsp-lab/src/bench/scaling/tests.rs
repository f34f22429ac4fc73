//! The cost model's fit and its counters.

use super::*;

#[test]
fn the_slope_of_a_power_law_is_its_exponent() {
    let xs = [1024.0, 2048.0, 4096.0, 8192.0];
    for e in [0.0, 1.0, 2.0, 0.5] {
        let ys: Vec<f64> = xs.iter().map(|x: &f64| 3e-4 * x.powf(e)).collect();
        assert!((slope(&xs, &ys) - e).abs() < 1e-12, "{e}");
    }
}

#[test]
fn the_counters_time_each_phase_and_count_its_work() {
    let m = mdp([300, 4, 3, 3]);
    let (penalty, w): (_, CoverageWork) =
        rlsp::penalties::relative_reachability_counted(&m, 0, 4).unwrap();
    assert_eq!(penalty, relative_reachability(&m, 0, 4).unwrap());
    assert!(
        w.coverage_operations() > 0.0 && w.shortfall_operations() > 0.0,
        "{w:?}"
    );
    assert!(
        w.coverage_seconds > 0.0 && w.shortfall_seconds > 0.0,
        "{w:?}"
    );
    assert!(w.bytes() > 0.0);
    let (_, w) = stepwise_aup(&m, 0, 4).unwrap();
    assert!(w.improvements >= 2 && w.evaluations > 0, "{w:?}");
    assert!(w.rows > 0 && w.entries >= w.rows * w.actions, "{w:?}");
    assert!(
        w.improvement_seconds > 0.0 && w.evaluation_seconds > 0.0,
        "{w:?}"
    );
    assert!(w.bytes() > 0.0);
}
