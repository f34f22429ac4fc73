//! Appendix B's identity: grad ln p(s_0 | theta) = (past - free +
//! correction) / tau, with the correction zero for deterministic dynamics.

use proptest::prelude::*;
use rlsp::inference::GradientAlgorithm;
use rlsp::{InferenceProblem, Initial, Prior, Problem};
use rlsp_core::testing::random_mdp;

fn check(
    ip: &InferenceProblem<'_>,
    theta: &[f64],
    tau: f64,
    deterministic: bool,
) -> Result<(), String> {
    let g = ip
        .log_likelihood_gradient(theta, GradientAlgorithm::Adjoint)
        .map_err(|e| e.to_string())?;
    let c = ip.feature_counts(theta).map_err(|e| e.to_string())?;
    for i in 0..theta.len() {
        let from_counts = (c.past[i] - c.free[i] + c.correction[i]) / tau;
        let scale = g.gradient[i].abs().max(1.0);
        if (from_counts - g.gradient[i]).abs() > 1e-8 * scale {
            return Err(format!("feature {i}: {from_counts} vs {}", g.gradient[i]));
        }
        if deterministic && c.correction[i].abs() > 1e-10 {
            return Err(format!(
                "feature {i}: correction {} for deterministic dynamics",
                c.correction[i]
            ));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(crate::seeded::config(64))]

    #[test]
    fn past_minus_free_plus_correction_is_the_gradient(
        seed in 0u64..1000, n in 2usize..10, na in 1usize..4, k in 1usize..4,
        h in 0usize..6, uniform in any::<bool>(), tau in 0.5f64..2.0,
    ) {
        let mdp = random_mdp(seed, n, na, 3, k);
        let theta: Vec<f64> = (0..3).map(|i| ((seed + 3 * i) as f64 * 0.61).sin()).collect();
        let s0 = (seed as usize / 3) % n;
        let start = if uniform { Initial::Uniform } else { Initial::Known(0) };
        let ip = InferenceProblem::new(&mdp, s0, &start, h, tau, Prior::None).unwrap();
        if ip.log_likelihood(&theta).is_err() {
            prop_assert!(ip.feature_counts(&theta).is_err());
            return Ok(());
        }
        let r = check(&ip, &theta, tau, k == 1);
        prop_assert!(r.is_ok(), "{:?}", r);
    }
}

#[test]
fn the_identity_holds_on_the_paper_problems() {
    for name in rlsp::PROBLEM_NAMES {
        let p = Problem::by_name(name).unwrap();
        let theta = p.true_theta().unwrap();
        let ip = InferenceProblem::new(
            p.mdp(),
            p.observed_state,
            &p.start,
            p.horizon,
            1.0,
            Prior::None,
        )
        .unwrap();
        check(&ip, theta, 1.0, p.mdp().is_deterministic())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        // past counts s_0's features at least once: the broken vases of
        // room's likely pasts are 0 (Alice walked around the vase).
        if name == "room/default" {
            let c = ip.feature_counts(theta).unwrap();
            assert!(c.past[0].abs() < 1e-12, "{:?}", c.past);
        }
    }
}
