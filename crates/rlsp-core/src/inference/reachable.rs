//! The part of an MDP that matters within H steps, as an MDP of its own.
//!
//! Every quantity of the likelihood at step t lives on the states of
//! `Layers` at t (reachable in exactly t steps from a start that can end
//! at s_0), so restricting the MDP to their union R is exact. A state of R
//! whose successors leave R can only be reached at the last step, where its
//! transitions are never used; it gets a self-loop so that the restriction
//! is a valid MDP. With a known start on a large MDP R is tiny (741 of the
//! 1,047,552 states of `room/grid-64-8` at H = 20), and so is it with a
//! uniform start when few states can reach s_0 (2,639 there); when R is
//! most of the MDP no copy is made.

use super::adjoint::{Layers, Outcomes};
use crate::bitset;
use crate::error::Result;
use crate::mdp::{TabularMdp, Transitions};

/// Restrict when R holds at most this fraction of the states; above it the
/// copy costs more than it saves.
const RESTRICT_BELOW: f64 = 0.5;

/// The MDP restricted to the states reachable within H steps.
#[derive(Clone, Debug)]
pub struct Restriction {
    /// The restricted MDP; state i is `states[i]` of the full MDP.
    pub mdp: TabularMdp,
    /// Full index of each restricted state, increasing.
    pub states: Vec<u32>,
    /// ln p(s_{-T}) over the restricted states.
    pub log_initial: Vec<f64>,
    /// Reachable layers on the restricted MDP.
    pub layers: Layers,
    /// The restricted MDP's pairs grouped by successor row.
    pub outcomes: Outcomes,
    /// s_0 in the restricted numbering, `None` if unreachable.
    pub observed: Option<usize>,
}

/// Restricts `mdp` to the states of `layers` (reachable within `horizon`
/// steps from a start that can end at s_0), with the prior kept on B_0's
/// starts only, or returns `None` when that is most of the MDP (or empty).
///
/// # Errors
/// Only if the restricted MDP fails [`TabularMdp::new`]'s checks, which
/// would be a bug.
pub(crate) fn restrict(
    mdp: &TabularMdp,
    layers: &Layers,
    log_initial: &[f64],
    horizon: usize,
    observed: usize,
) -> Result<Option<Restriction>> {
    let n = mdp.n_states();
    let states: Vec<u32> = (0..n)
        .filter(|&s| (0..=horizon).any(|t| layers.contains(t, s)))
        .map(|s| s as u32)
        .collect();
    if states.is_empty() || states.len() as f64 > RESTRICT_BELOW * n as f64 {
        return Ok(None);
    }
    let (sub, index) = sub_mdp(mdp, &states)?;
    // Only starts in B_0 reach s_0; dropping the others from the support
    // keeps every path of the restriction one of the full MDP (a self-loop
    // state, s_0 included, is then first entered at step H).
    let log_initial: Vec<f64> = states
        .iter()
        .map(|&s| {
            if layers.reaches(0, s as usize) {
                log_initial[s as usize]
            } else {
                f64::NEG_INFINITY
            }
        })
        .collect();
    let observed = match index[observed] {
        u32::MAX => None,
        i => Some(i as usize),
    };
    let outcomes = Outcomes::new(&sub);
    let layers = Layers::new(&sub, &log_initial, horizon, observed).with_outcomes(&sub, &outcomes);
    Ok(Some(Restriction {
        mdp: sub,
        states,
        log_initial,
        layers,
        outcomes,
        observed,
    }))
}

/// Grows `cone` (a bit set holding `frontier`) by at most `steps`
/// breadth-first rounds, `neighbours(s, add)` calling `add` on each
/// neighbour of s; stops early when a round adds nothing. Returns `false`
/// (and stops) once the cone would hold more than `limit` states.
fn breadth_first(
    cone: &mut [u64],
    mut frontier: Vec<usize>,
    steps: usize,
    limit: usize,
    neighbours: impl Fn(usize, &mut dyn FnMut(usize)),
) -> bool {
    let mut size = frontier.len();
    for _ in 0..steps {
        let mut next = Vec::new();
        for &s in &frontier {
            neighbours(s, &mut |s2| {
                if !bitset::contains(cone, s2) {
                    bitset::insert(cone, s2);
                    next.push(s2);
                }
            });
        }
        size += next.len();
        if size > limit {
            return false;
        }
        if next.is_empty() {
            break;
        }
        frontier = next;
    }
    true
}

/// The states a computation of log p(s_0 | H) for every H <= `steps` reads:
/// those reachable within `steps` steps from a start (a finite entry of
/// `log_initial`) that reaches `observed` within `steps` steps (no other
/// start contributes), increasing. `None` when they are more than half of
/// the MDP (then the copy costs more than it saves). A state of the cone
/// whose successors leave it is first reached at step `steps`. Returns the
/// states and ln p(s_{-T}) over them with only those starts kept (another
/// start inside the cone may be one step from its edge, where its
/// messages are not exact).
pub(super) fn evidence_cone(
    mdp: &TabularMdp,
    log_initial: &[f64],
    observed: usize,
    steps: usize,
) -> Option<(Vec<u32>, Vec<f64>)> {
    let (n, na) = (mdp.n_states(), mdp.n_actions());
    // Backward from s_0 over the predecessor rows (it costs the size of
    // the cone, not of the MDP), then forward from the starts found.
    let mut reaching = bitset::empty(n);
    bitset::insert(&mut reaching, observed);
    breadth_first(&mut reaching, vec![observed], steps, n, |s2, add| {
        for (sa, _) in mdp.predecessors(s2) {
            add(sa / na);
        }
    });
    let mut cone = bitset::empty(n);
    let mut starts = Vec::new();
    for s in bitset::ones(&reaching) {
        if log_initial[s] > f64::NEG_INFINITY {
            bitset::insert(&mut cone, s);
            starts.push(s);
        }
    }
    let limit = (RESTRICT_BELOW * n as f64) as usize;
    if starts.len() > limit {
        return None;
    }
    let within = breadth_first(&mut cone, starts, steps, limit, |s, add| {
        for a in 0..na {
            for &s2 in mdp.successors(s, a).indices() {
                add(s2 as usize);
            }
        }
    });
    if !within {
        return None;
    }
    let states: Vec<u32> = bitset::ones(&cone).map(|s| s as u32).collect();
    let starts = states
        .iter()
        .map(|&s| {
            let s = s as usize;
            if bitset::contains(&reaching, s) {
                log_initial[s]
            } else {
                f64::NEG_INFINITY
            }
        })
        .collect();
    Some((states, starts))
}

/// The MDP on `states` (increasing full indices) and the map from full to
/// restricted index (`u32::MAX` outside): transitions among them, with a
/// self-loop for every action of a state whose successors leave them.
///
/// # Errors
/// Only if the result fails [`TabularMdp::new`]'s checks, which would be a
/// bug.
pub(super) fn sub_mdp(mdp: &TabularMdp, states: &[u32]) -> Result<(TabularMdp, Vec<u32>)> {
    let mut index = vec![u32::MAX; mdp.n_states()];
    for (i, &s) in states.iter().enumerate() {
        index[s as usize] = i as u32;
    }
    let transitions = restricted_transitions(mdp, states, &index);
    let features = mdp.features().select_rows(states);
    let sub = TabularMdp::with_features(
        states.len(),
        mdp.n_actions(),
        mdp.noop(),
        transitions,
        features,
        mdp.feature_names().to_vec(),
    )?;
    Ok((sub, index))
}

/// The transitions among `states` (`index`: full -> restricted number,
/// `u32::MAX` outside), with a self-loop for every action of a state whose
/// successors leave them.
fn restricted_transitions(mdp: &TabularMdp, states: &[u32], index: &[u32]) -> Transitions {
    let (m, na) = (states.len(), mdp.n_actions());
    let mut offsets = Vec::with_capacity(m * na + 1);
    let mut successors = Vec::with_capacity(m * na);
    let mut probs = Vec::with_capacity(m * na);
    offsets.push(0u32);
    for (i, &s) in states.iter().enumerate() {
        let s = s as usize;
        let leaves = (0..na).any(|a| {
            mdp.successors(s, a)
                .indices()
                .iter()
                .any(|&j| index[j as usize] == u32::MAX)
        });
        for a in 0..na {
            if leaves {
                successors.push(i as u32);
                probs.push(1.0);
            } else {
                for (j, p) in mdp.successors(s, a).iter() {
                    successors.push(index[j]);
                    probs.push(p);
                }
            }
            offsets.push(successors.len() as u32);
        }
    }
    if mdp.is_deterministic() {
        Transitions::Deterministic { next: successors }
    } else {
        Transitions::Stochastic {
            offsets,
            successors,
            probs,
        }
    }
}
