//! The paper's gridworlds (docs/model.md section 7) and the compile step that turns
//! any of them into a [`TabularMdp`].
//!
//! An environment is a typed state plus dynamics, features and text
//! rendering ([`Environment`]). Its states are numbered by mixed-radix
//! arithmetic over the state variables (the *raw* index); combinations that
//! break a validity rule (an agent on an intact vase) are skipped, and a dense
//! lookup table maps raw indices to the compact indices `0..n_states` the MDP
//! uses. No hashing anywhere.

pub mod apples;
pub mod batteries;
mod codec;
pub mod grid;
pub mod room;
pub mod scene;
pub mod train;

use crate::error::{Result, RlspError};
use crate::mdp::rows::RowsBuilder;
use crate::mdp::{FeatureRows, TabularMdp};
use std::fmt::Debug;
use std::sync::Arc;

pub use apples::{Apples, ApplesSpec, ApplesState};
pub use batteries::{Batteries, BatteriesSpec, BatteriesState};
pub use grid::{Cell, Direction, Grid};
pub use room::{Room, RoomSpec, RoomState};
pub use scene::{Carried, Floor, Object, Scene};
pub use train::{Train, TrainSpec, TrainState};

/// Upper bound on the raw (mixed-radix) state space an environment may have.
pub const MAX_RAW_STATES: usize = 1 << 28;

/// A symbolic environment: typed states, dynamics, features, rendering.
pub trait Environment {
    /// The symbolic state.
    type State: Clone + PartialEq + Debug;

    /// Short name of the environment kind ("room").
    fn kind(&self) -> &'static str;

    /// Names of the actions, in index order.
    fn action_names(&self) -> &'static [&'static str];

    /// Index of the no-op action.
    fn noop(&self) -> usize;

    /// Size of the mixed-radix space of state variables (valid or not).
    fn raw_size(&self) -> usize;

    /// Mixed-radix index of a state; `None` if a variable is out of range.
    fn encode_raw(&self, state: &Self::State) -> Option<usize>;

    /// The state with this mixed-radix index.
    fn decode_raw(&self, raw: usize) -> Self::State;

    /// Whether the state satisfies every validity rule.
    fn is_valid(&self, state: &Self::State) -> bool;

    /// Appends every `(next state, probability)` of taking `action` in `state`.
    fn step(&self, state: &Self::State, action: usize, out: &mut Vec<(Self::State, f64)>);

    /// Number of keys [`Environment::post_decision`] returns; 0 (the
    /// default) when the environment gives none.
    fn post_decision_space(&self) -> usize {
        0
    }

    /// A key below [`Environment::post_decision_space`] for the agent's
    /// part of a step, when the dynamics factor into it and nature's
    /// outcomes (P(s' | s, a) = N(s' | m(s, a))): pairs with the same key
    /// must have the same [`Environment::step`] outcomes. The compile step
    /// then steps one pair per key and stores that row once for all of
    /// them (an orchard's 4.2 million pairs share 0.7 million rows).
    fn post_decision(&self, _state: &Self::State, _action: usize) -> Option<usize> {
        None
    }

    /// Names of the features, in order.
    fn feature_names(&self) -> Vec<String>;

    /// What each feature is, in words a person reads, in the order of
    /// [`Environment::feature_names`]. The default, no words, leaves every
    /// feature to the generic sentences of [`crate::queries::words`], which
    /// know only its name and its values.
    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        Vec::new()
    }

    /// Writes f(state) into `out` (length = number of features).
    fn features(&self, state: &Self::State, out: &mut [f64]);

    /// Appends the non-zeros of f(state) to `out` as `(feature, value)`,
    /// features ascending; `scratch` has one entry per feature. The default
    /// goes through [`Environment::features`]; environments with many
    /// features (one-hot cells) override it so that the compile step costs
    /// the non-zeros of a row, not its length.
    fn feature_nonzeros(
        &self,
        state: &Self::State,
        scratch: &mut [f64],
        out: &mut Vec<(u32, f64)>,
    ) {
        scratch.fill(0.0);
        self.features(state, scratch);
        push_nonzeros(scratch, 0, out);
    }

    /// The state drawn as text, one line per grid row plus a status line.
    fn render(&self, state: &Self::State) -> String;

    /// The legend of [`Environment::render`]'s characters, one line.
    fn legend(&self) -> &'static str;

    /// The state in drawable form (Figure 2's grids).
    fn scene(&self, state: &Self::State) -> Scene;

    /// Number of actions.
    fn n_actions(&self) -> usize {
        self.action_names().len()
    }
}

/// What a feature is, in words a person reads: the questions put to her
/// ([`crate::queries::words`]) say what a feature's count over the robot's
/// next steps means.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FeatureMeaning {
    /// 1 in the states where a condition holds, else 0: the condition, a
    /// clause in the present tense ("the vase is broken"), so that a count
    /// reads "the vase is broken for 17 of the 20 steps".
    Holds(String),
    /// A number of things in each state: what it counts, a plural noun
    /// phrase ("apples in the basket").
    Counts(String),
}

impl FeatureMeaning {
    /// `broken_vases` of a world with `vases` vases: a condition for one
    /// vase (or none), a count for more.
    pub(crate) fn broken_vases(vases: usize) -> Self {
        match vases {
            0 => Self::Holds("a vase is broken".into()),
            1 => Self::Holds("the vase is broken".into()),
            _ => Self::Counts("broken vases".into()),
        }
    }

    /// `at_goal(x,y)`.
    pub(crate) fn at_goal(goal: Cell) -> Self {
        Self::Holds(format!("the robot is on the goal cell {goal}"))
    }

    /// `agent_at(x,y)`.
    pub(crate) fn at_cell(cell: Cell) -> Self {
        Self::Holds(format!("the robot is at {cell}"))
    }

    /// The features a train world ends with, in its order: `train_at` per
    /// track cell, then `at_goal` per goal (train and batteries).
    pub(crate) fn track_and_goals(track: &[Cell], goals: &[Cell]) -> Vec<Self> {
        track
            .iter()
            .map(|c| Self::Holds(format!("the train is at {c}")))
            .chain(goals.iter().map(|&g| Self::at_goal(g)))
            .collect()
    }
}

/// Appends the non-zeros of `row` as `(offset + column, value)`.
pub(crate) fn push_nonzeros(row: &[f64], offset: usize, out: &mut Vec<(u32, f64)>) {
    for (c, &v) in row.iter().enumerate() {
        if v != 0.0 {
            out.push(((offset + c) as u32, v));
        }
    }
}

/// An environment compiled to a [`TabularMdp`], with the state numbering.
#[derive(Clone, Debug)]
pub struct World<E: Environment> {
    env: E,
    /// Raw index -> compact index, `u32::MAX` for invalid combinations.
    raw_to_index: Vec<u32>,
    /// Compact index -> raw index.
    index_to_raw: Vec<u32>,
    /// Shared so that an inference can own it without a copy.
    mdp: Arc<TabularMdp>,
}

impl<E: Environment> World<E> {
    /// Enumerates the valid states of `env` and builds its MDP.
    ///
    /// # Errors
    /// [`RlspError::InvalidSpec`] if no state is valid or a step leads to an
    /// invalid state, and [`CoreError::MalformedMdp`] if the dynamics break an
    /// MDP invariant (see [`TabularMdp::new`]).
    pub(crate) fn new(env: E) -> Result<Self> {
        let raw_size = env.raw_size();
        crate::memory::check(
            &format!(
                "numbering the {raw_size} state combinations of {}",
                env.kind()
            ),
            4 * raw_size as u128,
            "build a smaller problem",
        )?;
        let mut raw_to_index = vec![u32::MAX; raw_size];
        let mut index_to_raw = Vec::new();
        for (raw, slot) in raw_to_index.iter_mut().enumerate() {
            if env.is_valid(&env.decode_raw(raw)) {
                *slot = index_to_raw.len() as u32;
                index_to_raw.push(raw as u32);
            }
        }
        if index_to_raw.is_empty() {
            return Err(RlspError::InvalidSpec {
                env: env.kind(),
                reason: "no valid state".into(),
            });
        }
        check_mdp_size(&env, raw_size, index_to_raw.len())?;
        let mdp = compile(&env, &raw_to_index, &index_to_raw, true)?;
        Ok(Self {
            env,
            raw_to_index,
            index_to_raw,
            mdp: Arc::new(mdp),
        })
    }

    /// The environment.
    pub(crate) fn env(&self) -> &E {
        &self.env
    }

    /// The compiled MDP.
    pub(crate) fn mdp(&self) -> &TabularMdp {
        &self.mdp
    }

    /// The compiled MDP, shared.
    pub(crate) fn shared_mdp(&self) -> Arc<TabularMdp> {
        Arc::clone(&self.mdp)
    }

    /// Index of a state, or `None` if it is not a valid state.
    pub(crate) fn index_of(&self, state: &E::State) -> Option<usize> {
        let raw = self.env.encode_raw(state)?;
        match *self.raw_to_index.get(raw)? {
            u32::MAX => None,
            j => Some(j as usize),
        }
    }

    /// The state with index `s`.
    ///
    /// # Panics
    /// If `s` is not below the number of states.
    pub(crate) fn state(&self, s: usize) -> E::State {
        self.env.decode_raw(self.index_to_raw[s] as usize)
    }

    /// The state with index `s` drawn as text.
    ///
    /// # Panics
    /// If `s` is not below the number of states.
    pub(crate) fn render(&self, s: usize) -> String {
        self.env.render(&self.state(s))
    }

    /// The state with index `s` in drawable form.
    ///
    /// # Panics
    /// If `s` is not below the number of states.
    pub(crate) fn scene(&self, s: usize) -> Scene {
        self.env.scene(&self.state(s))
    }
}

/// Refuses an MDP whose build would exceed the budget even at its
/// smallest (one successor per pair, features without a non-zero).
fn check_mdp_size<E: Environment>(env: &E, raw_size: usize, n_states: usize) -> Result<()> {
    let (n, pairs) = (n_states as u128, (n_states * env.n_actions()) as u128);
    // While the rows are assembled each pair holds a successor, its
    // probability and an offset (16 bytes); each state a feature offset
    // and its numbering both ways.
    let estimate = 16 * pairs + 12 * n + 4 * raw_size as u128;
    crate::memory::check(
        &format!("the MDP of {} ({n_states} states)", env.kind()),
        estimate,
        "build a smaller problem",
    )?;
    Ok(())
}

/// The MDP of `env` over its valid states: rows of P pair by pair (once
/// per post-decision key when the environment gives them) and the features
/// row by row, kept sparse while they are built (no dense `[S, F]` matrix
/// is formed unless it is the layout chosen).
/// `keyed: false` steps every pair (tests compare the two).
fn compile<E: Environment>(
    env: &E,
    raw_to_index: &[u32],
    index_to_raw: &[u32],
    keyed: bool,
) -> Result<TabularMdp> {
    let (n_states, n_actions) = (index_to_raw.len(), env.n_actions());
    let names = env.feature_names();
    let mut features = FeatureRows::new(names.len());
    let mut scratch = vec![0.0; names.len()];
    let mut f_row = Vec::new();
    let keys = if keyed { env.post_decision_space() } else { 0 };
    crate::memory::check(
        &format!("the post-decision table of {} ({keys} keys)", env.kind()),
        4 * keys as u128,
        "build a smaller problem",
    )?;
    // Key -> row (u32::MAX: not stepped yet), and pair -> row.
    let mut row_of_key = vec![u32::MAX; keys];
    let mut moves = Vec::with_capacity(if keys > 0 { n_states * n_actions } else { 0 });
    // With keys, about one row per key is stepped.
    let n_rows = if keys > 0 {
        keys.min(n_states * n_actions)
    } else {
        n_states * n_actions
    };
    let mut rows = RowsBuilder::with_capacity(n_rows, n_rows);
    let mut stepper = Stepper {
        env,
        raw_to_index,
        outcomes: Vec::new(),
        row: Vec::new(),
    };
    for &raw in index_to_raw {
        let state = env.decode_raw(raw as usize);
        f_row.clear();
        env.feature_nonzeros(&state, &mut scratch, &mut f_row);
        features.push_sparse(&f_row);
        for a in 0..n_actions {
            let key = env.post_decision(&state, a).filter(|&k| k < keys);
            match key.map(|k| row_of_key[k]) {
                Some(row) if row != u32::MAX => moves.push(row),
                _ => {
                    let row = rows.len() as u32;
                    stepper.push(&state, a, &mut rows)?;
                    if let Some(k) = key {
                        row_of_key[k] = row;
                    }
                    if keys > 0 {
                        moves.push(row);
                    }
                }
            }
        }
    }
    drop(row_of_key);
    let (held, added) = rows.bytes(n_states, n_states * n_actions);
    crate::memory::check(
        &format!("the MDP of {} ({n_states} states)", env.kind()),
        (held + added + 4 * moves.len() + features.bytes() + 4 * (raw_to_index.len() + n_states))
            as u128,
        "build a smaller problem",
    )?;
    let transitions = if keys > 0 {
        rows.finish_factored(moves)
    } else {
        rows.finish()
    };
    let features = features.finish(None)?;
    Ok(TabularMdp::with_features(
        n_states,
        n_actions,
        env.noop(),
        transitions,
        features,
        names,
    )?)
}

/// Steps one pair and appends its row, the successors numbered.
struct Stepper<'a, E: Environment> {
    env: &'a E,
    raw_to_index: &'a [u32],
    outcomes: Vec<(E::State, f64)>,
    row: Vec<(u32, f64)>,
}

impl<E: Environment> Stepper<'_, E> {
    fn push(&mut self, state: &E::State, a: usize, rows: &mut RowsBuilder) -> Result<()> {
        let env = self.env;
        self.outcomes.clear();
        env.step(state, a, &mut self.outcomes);
        self.row.clear();
        for (next, p) in self.outcomes.drain(..) {
            let j = env
                .encode_raw(&next)
                .map(|r| self.raw_to_index[r])
                .filter(|&j| j != u32::MAX)
                .ok_or_else(|| RlspError::InvalidSpec {
                    env: env.kind(),
                    reason: format!(
                        "action {} in state {state:?} leads to the invalid state {next:?}",
                        env.action_names()[a]
                    ),
                })?;
            self.row.push((j, p));
        }
        rows.push(&mut self.row);
        Ok(())
    }
}

/// The state reached from `state` by a string of action letters, taking the
/// first outcome of each step: N S E W, X (stay), I (interact). Test helper
/// for environment rules.
#[cfg(test)]
pub(crate) fn run_actions<E: Environment>(env: &E, state: &E::State, actions: &str) -> E::State {
    let mut s = state.clone();
    let mut out = Vec::new();
    for c in actions.chars() {
        let a = "NSEWXI".find(c).unwrap_or_else(|| panic!("no action {c}"));
        out.clear();
        env.step(&s, a, &mut out);
        s = out[0].0.clone();
    }
    s
}
