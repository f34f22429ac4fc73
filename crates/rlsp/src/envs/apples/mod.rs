//! Apple collection (stochastic): pick apples from trees, drop them in a
//! basket; empty trees regrow.

use super::codec::MixedRadix;
use super::grid::{Cell, Direction, Grid};
use super::room::{check_cells, check_grid, check_object_count};
use super::scene::{Carried, Object, Scene};
use super::{Environment, FeatureMeaning};
use crate::error::{Result, RlspError};

/// The layout of an orchard.
#[derive(Clone, Debug, PartialEq)]
pub struct ApplesSpec {
    /// Grid size.
    pub grid: Grid,
    /// Tree cells (impassable), in state-variable order.
    pub trees: Vec<Cell>,
    /// The basket cell (impassable).
    pub basket: Cell,
    /// Most apples the basket holds; further drops are lost.
    pub capacity: usize,
    /// Probability that an empty tree regrows an apple in one step.
    pub regrowth: f64,
}

/// An orchard state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ApplesState {
    /// The way the agent faces (never [`Direction::Stay`]).
    pub facing: Direction,
    /// The agent's cell (a free cell).
    pub agent: Cell,
    /// Bit `i` set when tree `i` has an apple.
    pub apples: u64,
    /// Apples in the basket.
    pub basket: usize,
    /// Whether the agent carries an apple.
    pub carrying: bool,
}

/// The apple-collection environment.
#[derive(Clone, Debug)]
pub struct Apples {
    spec: ApplesSpec,
    /// Free cells ordered by x, then y (the feature order).
    free: Vec<Cell>,
    /// Per cell (row-major): index into `free`, or `None` for a tree/basket.
    free_index: Vec<Option<usize>>,
    tree_at: Vec<Option<usize>>,
    /// Numbers (facing, free cell, apples on the trees, basket, carrying).
    codec: MixedRadix<5>,
}

/// Action names: the four moves, stay, interact.
const ACTIONS: &[&str] = &["north", "south", "east", "west", "stay", "interact"];
/// Index of the interact action.
pub const INTERACT: usize = 5;

impl Apples {
    /// Builds an orchard from its layout.
    ///
    /// # Errors
    /// [`RlspError::InvalidSpec`] for cells outside the grid, a basket on a
    /// tree, no free cell, more than 20 trees, or a regrowth probability
    /// outside [0, 1].
    pub(crate) fn new(spec: ApplesSpec) -> Result<Self> {
        let kind = "apples";
        let invalid = |reason: String| Err(RlspError::InvalidSpec { env: kind, reason });
        check_grid(kind, spec.grid)?;
        check_cells(kind, spec.grid, "tree", &spec.trees)?;
        check_cells(kind, spec.grid, "basket", &[spec.basket])?;
        check_object_count(kind, "trees", spec.trees.len())?;
        if spec.trees.contains(&spec.basket) {
            return invalid(format!("the basket {} stands on a tree", spec.basket));
        }
        if !(0.0..=1.0).contains(&spec.regrowth) {
            return invalid(format!(
                "regrowth probability must be in [0, 1], got {}",
                spec.regrowth
            ));
        }
        let g = spec.grid;
        let mut tree_at = vec![None; g.n_cells()];
        for (i, t) in spec.trees.iter().enumerate() {
            tree_at[g.index(*t)] = Some(i);
        }
        let mut free = Vec::new();
        let mut free_index = vec![None; g.n_cells()];
        for x in 0..g.width {
            for y in 0..g.height {
                let c = Cell::new(x, y);
                if tree_at[g.index(c)].is_none() && c != spec.basket {
                    free_index[g.index(c)] = Some(free.len());
                    free.push(c);
                }
            }
        }
        if free.is_empty() {
            return invalid("no free cell for the agent".into());
        }
        let codec = MixedRadix::new(
            kind,
            [4, free.len(), 1 << spec.trees.len(), spec.capacity + 1, 2],
        )?;
        Ok(Self {
            spec,
            free,
            free_index,
            tree_at,
            codec,
        })
    }

    /// The layout.
    pub(crate) fn spec(&self) -> &ApplesSpec {
        &self.spec
    }

    /// Free cells in feature order (by x, then y).
    #[cfg(test)]
    pub(crate) fn free_cells(&self) -> &[Cell] {
        &self.free
    }

    fn is_free(&self, c: Cell) -> bool {
        self.free_index[self.spec.grid.index(c)].is_some()
    }

    /// The agent's part of a step: the move, the pick or the drop, before
    /// the trees regrow.
    fn decide(&self, s: &ApplesState, action: usize) -> ApplesState {
        let g = self.spec.grid;
        let mut next = *s;
        match Direction::from_index(action) {
            Some(Direction::Stay) => {}
            Some(dir) => {
                // A blocked move still turns the agent.
                next.facing = dir;
                if let Some(c) = g.neighbour(s.agent, dir).filter(|&c| self.is_free(c)) {
                    next.agent = c;
                }
            }
            None => {
                debug_assert_eq!(action, INTERACT);
                let front = g.neighbour(s.agent, s.facing);
                if s.carrying {
                    // The apple is always dropped; only the basket keeps it.
                    next.carrying = false;
                    if front == Some(self.spec.basket) {
                        next.basket = (s.basket + 1).min(self.spec.capacity);
                    }
                } else if let Some(i) = front.and_then(|c| self.tree_at[g.index(c)]) {
                    if s.apples >> i & 1 == 1 {
                        next.apples &= !(1 << i);
                        next.carrying = true;
                    }
                }
            }
        }
        next
    }
}

impl Environment for Apples {
    type State = ApplesState;

    fn kind(&self) -> &'static str {
        "apples"
    }

    fn action_names(&self) -> &'static [&'static str] {
        ACTIONS
    }

    fn noop(&self) -> usize {
        Direction::Stay as usize
    }

    fn raw_size(&self) -> usize {
        self.codec.size()
    }

    fn encode_raw(&self, s: &ApplesState) -> Option<usize> {
        let g = self.spec.grid;
        if !g.contains(s.agent) {
            return None;
        }
        // Facing the no-op (4) is out of the facing's range.
        self.codec.encode([
            s.facing as usize,
            self.free_index[g.index(s.agent)]?,
            usize::try_from(s.apples).ok()?,
            s.basket,
            usize::from(s.carrying),
        ])
    }

    fn decode_raw(&self, raw: usize) -> ApplesState {
        let [facing, cell, apples, basket, carrying] = self.codec.decode(raw);
        ApplesState {
            facing: Direction::ALL[facing],
            agent: self.free[cell],
            apples: apples as u64,
            basket,
            carrying: carrying == 1,
        }
    }

    fn is_valid(&self, _: &ApplesState) -> bool {
        true
    }

    fn step(&self, s: &ApplesState, action: usize, out: &mut Vec<(ApplesState, f64)>) {
        let next = self.decide(s, action);
        // Trees empty before the step regrow independently; one outcome per
        // subset of them.
        let all = (1u64 << self.spec.trees.len()) - 1;
        let empty = all & !s.apples;
        let n_empty = empty.count_ones() as i32;
        let p = self.spec.regrowth;
        let mut subset = empty;
        loop {
            let k = subset.count_ones() as i32;
            let prob = p.powi(k) * (1.0 - p).powi(n_empty - k);
            if prob > 0.0 {
                out.push((
                    ApplesState {
                        apples: next.apples | subset,
                        ..next
                    },
                    prob,
                ));
            }
            if subset == 0 {
                break;
            }
            subset = (subset - 1) & empty;
        }
    }

    /// Every raw state: a step that picks no apple leads, before the
    /// regrowth, to a state whose empty trees are the ones that were empty
    /// before, so nature's outcomes depend on that state alone (a pick is
    /// the one pair of its post-decision state, and gets no key).
    fn post_decision_space(&self) -> usize {
        self.codec.size()
    }

    fn post_decision(&self, s: &ApplesState, action: usize) -> Option<usize> {
        let next = self.decide(s, action);
        if next.apples == s.apples {
            self.encode_raw(&next)
        } else {
            None
        }
    }

    fn feature_names(&self) -> Vec<String> {
        let mut names = vec![
            "basket_apples".to_string(),
            "tree_apples".to_string(),
            "carrying".to_string(),
        ];
        names.extend(self.free.iter().map(|c| format!("agent_at{c}")));
        names
    }

    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        let mut words = vec![
            FeatureMeaning::Counts("apples in the basket".into()),
            FeatureMeaning::Counts("apples on the trees".into()),
            FeatureMeaning::Holds("the robot carries an apple".into()),
        ];
        words.extend(self.free.iter().map(|&c| FeatureMeaning::at_cell(c)));
        words
    }

    fn features(&self, s: &ApplesState, out: &mut [f64]) {
        out.fill(0.0);
        out[0] = s.basket as f64;
        out[1] = f64::from(s.apples.count_ones());
        out[2] = f64::from(u8::from(s.carrying));
        if let Some(i) = self.free_index[self.spec.grid.index(s.agent)] {
            out[3 + i] = 1.0;
        }
    }

    fn feature_nonzeros(&self, s: &ApplesState, _: &mut [f64], out: &mut Vec<(u32, f64)>) {
        // The counts, then the agent's one-hot cell as one entry.
        let head = [
            s.basket as f64,
            f64::from(s.apples.count_ones()),
            f64::from(u8::from(s.carrying)),
        ];
        super::push_nonzeros(&head, 0, out);
        if let Some(i) = self.free_index[self.spec.grid.index(s.agent)] {
            out.push(((3 + i) as u32, 1.0));
        }
    }

    fn legend(&self) -> &'static str {
        "^ v > < agent facing N S E W, @ tree with apple, o empty tree, B basket"
    }

    fn scene(&self, st: &ApplesState) -> Scene {
        let spec = &self.spec;
        let mut scene = Scene::new(spec.grid.width, spec.grid.height, st.agent);
        for (i, &c) in spec.trees.iter().enumerate() {
            scene.objects.push((
                c,
                Object::Tree {
                    apple: st.apples >> i & 1 == 1,
                },
            ));
        }
        scene
            .objects
            .push((spec.basket, Object::Basket { count: st.basket }));
        scene.objects.push((
            st.agent,
            Object::Agent {
                facing: Some(st.facing),
                carrying: st.carrying.then_some(Carried::Apple),
            },
        ));
        scene.status = format!(
            "basket {}/{}, carrying: {}",
            st.basket,
            spec.capacity,
            if st.carrying { "yes" } else { "no" }
        );
        scene.finish()
    }

    fn render(&self, s: &ApplesState) -> String {
        let g = self.spec.grid;
        let mut text = g.draw(|c| {
            if c == s.agent {
                ['^', 'v', '>', '<', 'A'][s.facing as usize]
            } else if c == self.spec.basket {
                'B'
            } else if let Some(i) = self.tree_at[g.index(c)] {
                if s.apples >> i & 1 == 1 {
                    '@'
                } else {
                    'o'
                }
            } else {
                '.'
            }
        });
        text.push_str(&format!(
            "basket: {}/{}, carrying: {}\n",
            s.basket,
            self.spec.capacity,
            if s.carrying { "yes" } else { "no" }
        ));
        text
    }
}

#[cfg(test)]
mod tests;
