//! Apple collection (stochastic): pick apples from trees, drop them in a
//! basket; empty trees regrow.

use super::grid::{Cell, Direction, Grid};
use super::room::{check_cells, check_grid, check_object_count};
use super::scene::{Carried, Object, Scene};
use super::{raw_space, Environment};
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
    raw_size: usize,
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
    pub fn new(spec: ApplesSpec) -> Result<Self> {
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
        let raw_size = raw_space(
            kind,
            &[4, free.len(), 1 << spec.trees.len(), spec.capacity + 1, 2],
        )?;
        Ok(Self {
            spec,
            free,
            free_index,
            tree_at,
            raw_size,
        })
    }

    /// The layout.
    pub fn spec(&self) -> &ApplesSpec {
        &self.spec
    }

    /// Free cells in feature order (by x, then y).
    pub fn free_cells(&self) -> &[Cell] {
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
        self.raw_size
    }

    fn encode_raw(&self, s: &ApplesState) -> Option<usize> {
        let g = self.spec.grid;
        if !g.contains(s.agent)
            || s.facing == Direction::Stay
            || s.apples >> self.spec.trees.len() != 0
            || s.basket > self.spec.capacity
        {
            return None;
        }
        let cell = self.free_index[g.index(s.agent)]?;
        let n_free = self.free.len();
        let n_masks = 1usize << self.spec.trees.len();
        Some(
            s.facing as usize
                + 4 * (cell
                    + n_free
                        * (s.apples as usize
                            + n_masks
                                * (s.basket + (self.spec.capacity + 1) * usize::from(s.carrying)))),
        )
    }

    fn decode_raw(&self, raw: usize) -> ApplesState {
        let n_free = self.free.len();
        let n_masks = 1usize << self.spec.trees.len();
        let mut rest = raw;
        let facing = Direction::ALL[rest % 4];
        rest /= 4;
        let agent = self.free[rest % n_free];
        rest /= n_free;
        let apples = (rest % n_masks) as u64;
        rest /= n_masks;
        let basket = rest % (self.spec.capacity + 1);
        let carrying = rest / (self.spec.capacity + 1) == 1;
        ApplesState {
            facing,
            agent,
            apples,
            basket,
            carrying,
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
        self.raw_size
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
mod tests {
    use super::*;
    use crate::envs::{run_actions, World};
    use crate::inference::adjoint::Outcomes;

    fn paper_apples() -> Apples {
        Apples::new(ApplesSpec {
            grid: Grid {
                width: 3,
                height: 5,
            },
            trees: vec![Cell::new(0, 0), Cell::new(2, 0), Cell::new(2, 4)],
            basket: Cell::new(1, 2),
            capacity: 10,
            regrowth: 0.1,
        })
        .unwrap()
    }

    fn state(facing: Direction, x: usize, y: usize, apples: u64) -> ApplesState {
        ApplesState {
            facing,
            agent: Cell::new(x, y),
            apples,
            basket: 0,
            carrying: false,
        }
    }

    #[test]
    fn rows_stepped_once_per_post_decision_state_equal_rows_stepped_per_pair() {
        for regrowth in [0.1, 0.5, 0.0, 1.0] {
            let env = Apples::new(ApplesSpec {
                capacity: 2,
                regrowth,
                ..paper_apples().spec
            })
            .unwrap();
            let world = World::new(env.clone()).unwrap();
            let keyed = world.mdp();
            let every_pair =
                super::super::compile(&env, &world.raw_to_index, &world.index_to_raw, false)
                    .unwrap();
            assert_eq!(keyed.to_rows(), every_pair.to_rows(), "regrowth {regrowth}");
            assert_eq!(keyed.is_deterministic(), every_pair.is_deterministic());
            // The keys group the pairs exactly as bit-identical rows do, in
            // the same order, so the kernels' sums run in the same order.
            let (a, b) = (Outcomes::new(keyed), Outcomes::new(&every_pair));
            assert_eq!(a.moves(), b.moves(), "regrowth {regrowth}");
            if (0.0..1.0).contains(&regrowth) && regrowth > 0.0 {
                assert!(keyed.n_rows() * 4 < keyed.n_states() * keyed.n_actions());
            }
        }
    }

    #[test]
    fn paper_orchard_has_7744_states_and_the_paper_cell_order() {
        let env = paper_apples();
        let cells: Vec<_> = env.free_cells().iter().map(|c| (c.x, c.y)).collect();
        assert_eq!(
            cells,
            vec![
                (0, 1),
                (0, 2),
                (0, 3),
                (0, 4),
                (1, 0),
                (1, 1),
                (1, 3),
                (1, 4),
                (2, 1),
                (2, 2),
                (2, 3)
            ]
        );
        let world = World::new(env).unwrap();
        assert_eq!(world.mdp().n_states(), 7744);
        assert_eq!(world.mdp().n_features(), 14);
        assert!(!world.mdp().is_deterministic());
    }

    #[test]
    fn regrowth_outcomes_sum_to_one_and_a_picked_apple_does_not_regrow() {
        let env = paper_apples();
        // At (1,0) facing west towards the full tree (0,0); tree (2,0) empty.
        let s = state(Direction::West, 1, 0, 0b101);
        let mut out = Vec::new();
        env.step(&s, INTERACT, &mut out);
        // Only tree 1 was empty before the step: two outcomes.
        assert_eq!(out.len(), 2);
        assert!((out.iter().map(|o| o.1).sum::<f64>() - 1.0).abs() < 1e-15);
        for (next, p) in &out {
            assert!(next.carrying);
            assert_eq!(next.apples & 1, 0, "the tree just picked stays empty");
            let regrown = next.apples & 0b010 != 0;
            assert!((p - if regrown { 0.1 } else { 0.9 }).abs() < 1e-15);
        }
        // All three empty: eight outcomes.
        for a in 0..6 {
            out.clear();
            env.step(&state(Direction::North, 1, 1, 0), a, &mut out);
            assert_eq!(out.len(), 8);
            assert!((out.iter().map(|o| o.1).sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn moves_turn_and_trees_block() {
        let env = paper_apples();
        let s = state(Direction::South, 1, 1, 0b111);
        // North from (1,1) to (1,0); west is the tree (0,0): turn only.
        let t = run_actions(&env, &s, "NW");
        assert_eq!((t.agent, t.facing), (Cell::new(1, 0), Direction::West));
        // South from (1,1) is the basket: blocked.
        let t = run_actions(&env, &s, "S");
        assert_eq!((t.agent, t.facing), (Cell::new(1, 1), Direction::South));
        // Stay and interact never turn.
        let t = run_actions(&env, &s, "XI");
        assert_eq!(t.facing, Direction::South);
    }

    #[test]
    fn apples_go_into_the_basket_or_are_lost() {
        let env = paper_apples();
        // Pick from (0,0) standing at (1,0) facing west, walk to (1,1), face
        // south to the basket and drop.
        let s = state(Direction::West, 1, 0, 0b111);
        let t = run_actions(&env, &s, "ISI");
        assert_eq!(t.basket, 1);
        assert!(!t.carrying);
        // Dropping anywhere else loses the apple.
        let t = run_actions(&env, &s, "IEI");
        assert_eq!((t.basket, t.carrying), (0, false));
        // A full basket does not overflow.
        let full = ApplesState {
            basket: 10,
            carrying: true,
            ..state(Direction::South, 1, 1, 0b111)
        };
        let t = run_actions(&env, &full, "I");
        assert_eq!((t.basket, t.carrying), (10, false));
        // Interacting with an empty tree does nothing.
        let t = run_actions(&env, &state(Direction::West, 1, 0, 0b110), "I");
        assert!(!t.carrying);
    }

    #[test]
    fn features_count_apples_and_locate_the_agent() {
        let env = paper_apples();
        let s = ApplesState {
            basket: 2,
            carrying: true,
            ..state(Direction::South, 1, 1, 0b101)
        };
        let mut f = vec![0.0; 14];
        env.features(&s, &mut f);
        assert_eq!(&f[..3], &[2.0, 2.0, 1.0]);
        // (1,1) is the sixth free cell.
        assert_eq!(f[3 + 5], 1.0);
        assert_eq!(f.iter().skip(3).sum::<f64>(), 1.0);
    }
}
