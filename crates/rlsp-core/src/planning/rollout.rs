//! Sampled trajectories of a policy (the robot's drawn path in
//! evaluations and Figure 2).

use super::Policy;
use crate::error::Result;
use crate::mdp::TabularMdp;
use rand::Rng;

/// One sampled trajectory: `H + 1` states and `H` actions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Trajectory {
    /// States s_0 ..= s_H.
    pub states: Vec<usize>,
    /// Actions a_0 .. a_{H-1}.
    pub actions: Vec<usize>,
}

/// [`rollout`] with the generator every front end uses for a seed
/// (ChaCha8), so that a seed names the same trajectory in Rust, on the
/// command line and in Python.
///
/// # Errors
/// [`crate::CoreError::StateIndex`] for a bad start.
pub fn rollout_seeded(
    mdp: &TabularMdp,
    policy: &Policy,
    start: usize,
    seed: u64,
) -> Result<Trajectory> {
    use rand::SeedableRng;
    rollout(
        mdp,
        policy,
        start,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed),
    )
}

/// Samples a trajectory of `policy` from `start` with the given generator.
///
/// # Errors
/// [`crate::CoreError::StateIndex`] for a bad start.
pub fn rollout<R: Rng + ?Sized>(
    mdp: &TabularMdp,
    policy: &Policy,
    start: usize,
    rng: &mut R,
) -> Result<Trajectory> {
    mdp.check_state("start state", start)?;
    let mut states = vec![start];
    let mut actions = Vec::with_capacity(policy.horizon);
    let mut s = start;
    for t in 0..policy.horizon {
        let a = sample(policy.row(t, s).iter().copied().enumerate(), rng);
        s = sample(mdp.successors(s, a).iter(), rng);
        actions.push(a);
        states.push(s);
    }
    Ok(Trajectory { states, actions })
}

/// Draws an index from `(index, probability)` pairs that sum to one.
fn sample<R: Rng + ?Sized>(items: impl Iterator<Item = (usize, f64)>, rng: &mut R) -> usize {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    let mut last = 0;
    for (i, p) in items {
        if p <= 0.0 {
            continue;
        }
        acc += p;
        last = i;
        if u < acc {
            return i;
        }
    }
    last
}
