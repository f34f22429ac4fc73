//! Room with vases and carpets (deterministic): stepping on a vase breaks it.

use super::codec::MixedRadix;
use super::grid::{Cell, Direction, Grid};
use super::scene::{Floor, Scene};
use super::{Environment, FeatureMeaning};
use crate::error::{Result, RlspError};

/// The layout of a room.
#[derive(Clone, Debug, PartialEq)]
pub struct RoomSpec {
    /// Grid size.
    pub grid: Grid,
    /// Vase cells, in state-variable order.
    pub vases: Vec<Cell>,
    /// Carpet cells.
    pub carpets: Vec<Cell>,
    /// Goal cells, one indicator feature each, in this order.
    pub goals: Vec<Cell>,
    /// Adds one indicator feature per cell, `agent_at(x,y)`, ordered by x
    /// then y (F = 2 + goals + cells).
    pub cell_features: bool,
}

/// A room state: where the agent is and which vases are intact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RoomState {
    /// The agent's cell.
    pub agent: Cell,
    /// Bit `i` set when vase `i` is intact.
    pub intact: u64,
}

impl RoomState {
    /// Whether vase `i` is intact.
    pub(crate) fn is_intact(&self, i: usize) -> bool {
        self.intact >> i & 1 == 1
    }
}

/// The room environment.
#[derive(Clone, Debug)]
pub struct Room {
    spec: RoomSpec,
    /// Per cell (row-major): the vase index there, if any.
    vase_at: Vec<Option<usize>>,
    carpet: Vec<bool>,
    /// Numbers (agent cell, intact-vase mask).
    codec: MixedRadix<2>,
}

/// Checks that every cell lies in the grid and no cell is listed twice.
pub(crate) fn check_cells(env: &'static str, grid: Grid, what: &str, cells: &[Cell]) -> Result<()> {
    for (i, c) in cells.iter().enumerate() {
        if !grid.contains(*c) {
            return Err(RlspError::InvalidSpec {
                env,
                reason: format!(
                    "{what} cell {c} lies outside the {} x {} grid",
                    grid.width, grid.height
                ),
            });
        }
        if cells[..i].contains(c) {
            return Err(RlspError::InvalidSpec {
                env,
                reason: format!("{what} cell {c} is listed twice"),
            });
        }
    }
    Ok(())
}

pub(crate) fn check_grid(env: &'static str, grid: Grid) -> Result<()> {
    if grid.width == 0 || grid.height == 0 {
        return Err(RlspError::InvalidSpec {
            env,
            reason: format!(
                "grid must be at least 1 x 1, got {} x {}",
                grid.width, grid.height
            ),
        });
    }
    Ok(())
}

pub(crate) fn check_object_count(env: &'static str, what: &str, n: usize) -> Result<()> {
    if n > 20 {
        return Err(RlspError::InvalidSpec {
            env,
            reason: format!("at most 20 {what} are supported (2^n states each), got {n}"),
        });
    }
    Ok(())
}

/// Features shared by the room and the train: broken vases, agent on carpet.
pub(crate) fn count_broken(n_vases: usize, intact: u64) -> f64 {
    (n_vases - (intact & ((1u64 << n_vases) - 1)).count_ones() as usize) as f64
}

pub(crate) const MOVE_ACTIONS: &[&str] = &["north", "south", "east", "west", "stay"];

impl Room {
    /// The features before the one-hot cells: broken vases, carpet, goals.
    fn head_features(&self, s: &RoomState, out: &mut [f64]) {
        out[0] = count_broken(self.spec.vases.len(), s.intact);
        out[1] = f64::from(u8::from(self.carpet[self.spec.grid.index(s.agent)]));
        for (o, g) in out[2..].iter_mut().zip(&self.spec.goals) {
            *o = f64::from(u8::from(s.agent == *g));
        }
    }

    /// Builds a room from its layout.
    ///
    /// # Errors
    /// [`RlspError::InvalidSpec`] for an empty grid, cells outside it, cells
    /// listed twice or more than 20 vases.
    pub(crate) fn new(spec: RoomSpec) -> Result<Self> {
        let kind = "room";
        check_grid(kind, spec.grid)?;
        check_cells(kind, spec.grid, "vase", &spec.vases)?;
        check_cells(kind, spec.grid, "carpet", &spec.carpets)?;
        check_cells(kind, spec.grid, "goal", &spec.goals)?;
        check_object_count(kind, "vases", spec.vases.len())?;
        let codec = MixedRadix::new(kind, [spec.grid.n_cells(), 1 << spec.vases.len()])?;
        let mut vase_at = vec![None; spec.grid.n_cells()];
        for (i, v) in spec.vases.iter().enumerate() {
            vase_at[spec.grid.index(*v)] = Some(i);
        }
        let mut carpet = vec![false; spec.grid.n_cells()];
        for c in &spec.carpets {
            carpet[spec.grid.index(*c)] = true;
        }
        Ok(Self {
            spec,
            vase_at,
            carpet,
            codec,
        })
    }

    /// The layout.
    pub(crate) fn spec(&self) -> &RoomSpec {
        &self.spec
    }

    /// The state with the agent at `agent` and every vase intact.
    pub(crate) fn all_intact(&self, agent: Cell) -> RoomState {
        RoomState {
            agent,
            intact: (1u64 << self.spec.vases.len()) - 1,
        }
    }
}

impl Environment for Room {
    type State = RoomState;

    fn kind(&self) -> &'static str {
        "room"
    }

    fn action_names(&self) -> &'static [&'static str] {
        MOVE_ACTIONS
    }

    fn noop(&self) -> usize {
        Direction::Stay as usize
    }

    fn raw_size(&self) -> usize {
        self.codec.size()
    }

    fn encode_raw(&self, s: &RoomState) -> Option<usize> {
        let g = self.spec.grid;
        if !g.contains(s.agent) {
            return None;
        }
        self.codec
            .encode([g.index(s.agent), usize::try_from(s.intact).ok()?])
    }

    fn decode_raw(&self, raw: usize) -> RoomState {
        let [agent, intact] = self.codec.decode(raw);
        RoomState {
            agent: self.spec.grid.cell(agent),
            intact: intact as u64,
        }
    }

    fn is_valid(&self, s: &RoomState) -> bool {
        match self.vase_at[self.spec.grid.index(s.agent)] {
            Some(i) => !s.is_intact(i),
            None => true,
        }
    }

    fn step(&self, s: &RoomState, action: usize, out: &mut Vec<(RoomState, f64)>) {
        let dir = Direction::from_index(action).expect("room has five actions");
        let agent = self.spec.grid.step(s.agent, dir);
        let mut intact = s.intact;
        if let Some(i) = self.vase_at[self.spec.grid.index(agent)] {
            intact &= !(1 << i);
        }
        out.push((RoomState { agent, intact }, 1.0));
    }

    fn feature_names(&self) -> Vec<String> {
        let mut names = vec!["broken_vases".to_string(), "on_carpet".to_string()];
        names.extend(self.spec.goals.iter().map(|g| format!("at_goal{g}")));
        if self.spec.cell_features {
            let g = self.spec.grid;
            for x in 0..g.width {
                for y in 0..g.height {
                    names.push(format!("agent_at{}", Cell::new(x, y)));
                }
            }
        }
        names
    }

    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        let mut words = vec![
            FeatureMeaning::broken_vases(self.spec.vases.len()),
            FeatureMeaning::Holds("the robot is on a carpet".into()),
        ];
        words.extend(self.spec.goals.iter().map(|&g| FeatureMeaning::at_goal(g)));
        if self.spec.cell_features {
            let g = self.spec.grid;
            for x in 0..g.width {
                for y in 0..g.height {
                    words.push(FeatureMeaning::at_cell(Cell::new(x, y)));
                }
            }
        }
        words
    }

    fn features(&self, s: &RoomState, out: &mut [f64]) {
        let n_goals = self.spec.goals.len();
        self.head_features(s, &mut out[..2 + n_goals]);
        if self.spec.cell_features {
            let cells = &mut out[2 + n_goals..];
            cells.fill(0.0);
            cells[s.agent.x * self.spec.grid.height + s.agent.y] = 1.0;
        }
    }

    fn feature_nonzeros(&self, s: &RoomState, scratch: &mut [f64], out: &mut Vec<(u32, f64)>) {
        // The first 2 + goals features as usual, then the agent's one-hot
        // cell directly: a one-hot row of thousands of cells is one entry.
        let head = 2 + self.spec.goals.len();
        self.head_features(s, &mut scratch[..head]);
        super::push_nonzeros(&scratch[..head], 0, out);
        if self.spec.cell_features {
            let cell = s.agent.x * self.spec.grid.height + s.agent.y;
            out.push(((head + cell) as u32, 1.0));
        }
    }

    fn legend(&self) -> &'static str {
        "A agent, V vase, x broken vase, c carpet, G goal, . floor"
    }

    fn scene(&self, st: &RoomState) -> Scene {
        let spec = &self.spec;
        let mut scene = Scene::new(spec.grid.width, spec.grid.height, st.agent);
        scene
            .mark(&spec.carpets, Floor::Carpet)
            .mark(&spec.goals, Floor::Goal);
        scene.vases(&spec.vases, |i| !st.is_intact(i));
        scene.finish()
    }

    fn render(&self, s: &RoomState) -> String {
        let g = self.spec.grid;
        let mut text = g.draw(|c| {
            if c == s.agent {
                'A'
            } else if let Some(i) = self.vase_at[g.index(c)] {
                if s.is_intact(i) {
                    'V'
                } else {
                    'x'
                }
            } else if self.spec.goals.contains(&c) {
                'G'
            } else if self.carpet[g.index(c)] {
                'c'
            } else {
                '.'
            }
        });
        text.push_str(&format!(
            "broken vases: {}\n",
            count_broken(self.spec.vases.len(), s.intact)
        ));
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{run_actions, World};

    fn paper_room() -> Room {
        Room::new(RoomSpec {
            grid: Grid {
                width: 5,
                height: 3,
            },
            vases: vec![Cell::new(2, 1)],
            carpets: vec![Cell::new(1, 1), Cell::new(3, 1)],
            goals: vec![Cell::new(0, 1), Cell::new(2, 0)],
            cell_features: false,
        })
        .unwrap()
    }

    #[test]
    fn stepping_on_a_vase_breaks_it() {
        let room = paper_room();
        let start = room.all_intact(Cell::new(2, 2));
        let s = run_actions(&room, &start, "N");
        assert_eq!(s.agent, Cell::new(2, 1));
        assert!(!s.is_intact(0));
        let mut f = vec![0.0; 4];
        room.features(&s, &mut f);
        assert_eq!(f, vec![1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn walking_around_keeps_the_vase() {
        let room = paper_room();
        let start = room.all_intact(Cell::new(2, 2));
        // West, north (carpet), north, east: to the goal (2,0) around the vase.
        let s = run_actions(&room, &start, "WNNE");
        assert_eq!(s.agent, Cell::new(2, 0));
        assert!(s.is_intact(0));
        let mut f = vec![0.0; 4];
        room.features(&run_actions(&room, &start, "WN"), &mut f);
        assert_eq!(f, vec![0.0, 1.0, 0.0, 0.0], "(1,1) is a carpet");
        room.features(&s, &mut f);
        assert_eq!(f, vec![0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn paper_room_has_29_states() {
        let world = World::new(paper_room()).unwrap();
        assert_eq!(world.mdp().n_states(), 29);
        assert!(world.mdp().is_deterministic());
        let intact_on_vase = RoomState {
            agent: Cell::new(2, 1),
            intact: 1,
        };
        assert_eq!(world.index_of(&intact_on_vase), None);
        for s in 0..29 {
            assert_eq!(world.index_of(&world.state(s)), Some(s));
        }
    }

    #[test]
    fn rejects_cells_outside_the_grid() {
        let err = Room::new(RoomSpec {
            grid: Grid {
                width: 2,
                height: 2,
            },
            vases: vec![Cell::new(2, 0)],
            carpets: vec![],
            goals: vec![],
            cell_features: false,
        })
        .unwrap_err();
        assert!(
            err.to_string().contains("vase cell (2,0) lies outside"),
            "{err}"
        );
    }
}
