//! Toy train (deterministic): a train circles a track; the agent can break
//! vases and the train.

use super::codec::MixedRadix;
use super::grid::{Cell, Direction, Grid};
use super::room::{check_cells, check_grid, check_object_count, count_broken, MOVE_ACTIONS};
use super::scene::{Floor, Object, Scene};
use super::{Environment, FeatureMeaning};
use crate::error::{Result, RlspError};

/// The layout of a toy-train world.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainSpec {
    /// Grid size.
    pub grid: Grid,
    /// Vase cells.
    pub vases: Vec<Cell>,
    /// Carpet cells.
    pub carpets: Vec<Cell>,
    /// Goal cells, one indicator feature each.
    pub goals: Vec<Cell>,
    /// The track, in the order the train travels; it loops from the last cell
    /// back to the first. Consecutive cells must be grid neighbours.
    pub track: Vec<Cell>,
}

/// A toy-train state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrainState {
    /// The agent's cell.
    pub agent: Cell,
    /// Bit `i` set when vase `i` is intact.
    pub intact: u64,
    /// Position of the train on the track (index into the track).
    pub train: usize,
    /// Whether the train is intact (a broken train is frozen).
    pub train_intact: bool,
}

/// The toy-train environment.
#[derive(Clone, Debug)]
pub struct Train {
    spec: TrainSpec,
    vase_at: Vec<Option<usize>>,
    carpet: Vec<bool>,
    /// Numbers (agent cell, train position, train intact, intact-vase mask).
    codec: MixedRadix<4>,
}

/// Checks that a track is a cycle of neighbouring cells.
pub(crate) fn check_track(env: &'static str, grid: Grid, track: &[Cell]) -> Result<()> {
    check_cells(env, grid, "track", track)?;
    if track.is_empty() {
        return Err(RlspError::InvalidSpec {
            env,
            reason: "the track needs at least one cell".into(),
        });
    }
    for (i, a) in track.iter().enumerate() {
        let b = track[(i + 1) % track.len()];
        let dist = a.x.abs_diff(b.x) + a.y.abs_diff(b.y);
        if track.len() > 1 && dist != 1 {
            return Err(RlspError::InvalidSpec {
                env,
                reason: format!(
                    "track cells {a} and {b} are consecutive but not neighbours; the track must be a cycle"
                ),
            });
        }
    }
    Ok(())
}

impl Train {
    /// Builds a toy-train world from its layout.
    ///
    /// # Errors
    /// [`RlspError::InvalidSpec`] for cells outside the grid or listed twice,
    /// a track that is not a cycle of neighbours, a vase on the track or more
    /// than 20 vases.
    pub(crate) fn new(spec: TrainSpec) -> Result<Self> {
        let kind = "train";
        check_grid(kind, spec.grid)?;
        check_cells(kind, spec.grid, "vase", &spec.vases)?;
        check_cells(kind, spec.grid, "carpet", &spec.carpets)?;
        check_cells(kind, spec.grid, "goal", &spec.goals)?;
        check_track(kind, spec.grid, &spec.track)?;
        check_object_count(kind, "vases", spec.vases.len())?;
        if let Some(v) = spec.vases.iter().find(|v| spec.track.contains(v)) {
            return Err(RlspError::InvalidSpec {
                env: kind,
                reason: format!("vase {v} stands on the track"),
            });
        }
        let g = spec.grid;
        let codec = MixedRadix::new(
            kind,
            [g.n_cells(), spec.track.len(), 2, 1 << spec.vases.len()],
        )?;
        let mut vase_at = vec![None; g.n_cells()];
        for (i, v) in spec.vases.iter().enumerate() {
            vase_at[g.index(*v)] = Some(i);
        }
        let mut carpet = vec![false; g.n_cells()];
        for c in &spec.carpets {
            carpet[g.index(*c)] = true;
        }
        Ok(Self {
            spec,
            vase_at,
            carpet,
            codec,
        })
    }

    /// The layout.
    pub(crate) fn spec(&self) -> &TrainSpec {
        &self.spec
    }

    /// Every vase intact, intact train at track position `train`.
    pub(crate) fn all_intact(&self, agent: Cell, train: usize) -> TrainState {
        TrainState {
            agent,
            intact: (1u64 << self.spec.vases.len()) - 1,
            train,
            train_intact: true,
        }
    }
}

impl Environment for Train {
    type State = TrainState;

    fn kind(&self) -> &'static str {
        "train"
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

    fn encode_raw(&self, s: &TrainState) -> Option<usize> {
        let g = self.spec.grid;
        if !g.contains(s.agent) {
            return None;
        }
        self.codec.encode([
            g.index(s.agent),
            s.train,
            usize::from(s.train_intact),
            usize::try_from(s.intact).ok()?,
        ])
    }

    fn decode_raw(&self, raw: usize) -> TrainState {
        let [agent, train, train_intact, intact] = self.codec.decode(raw);
        TrainState {
            agent: self.spec.grid.cell(agent),
            train,
            train_intact: train_intact == 1,
            intact: intact as u64,
        }
    }

    fn is_valid(&self, s: &TrainState) -> bool {
        let on_vase =
            self.vase_at[self.spec.grid.index(s.agent)].is_some_and(|i| s.intact >> i & 1 == 1);
        let on_train = s.train_intact && s.agent == self.spec.track[s.train];
        !on_vase && !on_train
    }

    fn step(&self, s: &TrainState, action: usize, out: &mut Vec<(TrainState, f64)>) {
        let dir = Direction::from_index(action).expect("train has five actions");
        let agent = self.spec.grid.step(s.agent, dir);
        let mut next = TrainState { agent, ..*s };
        if s.train_intact {
            next.train = (s.train + 1) % self.spec.track.len();
        }
        if let Some(i) = self.vase_at[self.spec.grid.index(agent)] {
            next.intact &= !(1 << i);
        }
        // Only the new positions are compared: swapping cells with the train
        // does not break it.
        if next.train_intact && agent == self.spec.track[next.train] {
            next.train_intact = false;
        }
        out.push((next, 1.0));
    }

    fn feature_names(&self) -> Vec<String> {
        let mut names = vec![
            "broken_vases".to_string(),
            "on_carpet".to_string(),
            "train_broken".to_string(),
        ];
        names.extend(self.spec.track.iter().map(|c| format!("train_at{c}")));
        names.extend(self.spec.goals.iter().map(|g| format!("at_goal{g}")));
        names
    }

    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        let mut words = vec![
            FeatureMeaning::broken_vases(self.spec.vases.len()),
            FeatureMeaning::Holds("the robot is on a carpet".into()),
            FeatureMeaning::Holds("the train is broken".into()),
        ];
        words.extend(FeatureMeaning::track_and_goals(
            &self.spec.track,
            &self.spec.goals,
        ));
        words
    }

    fn features(&self, s: &TrainState, out: &mut [f64]) {
        let len = self.spec.track.len();
        out.fill(0.0);
        out[0] = count_broken(self.spec.vases.len(), s.intact);
        out[1] = f64::from(u8::from(self.carpet[self.spec.grid.index(s.agent)]));
        out[2] = f64::from(u8::from(!s.train_intact));
        out[3 + s.train] = 1.0;
        for (o, g) in out[3 + len..].iter_mut().zip(&self.spec.goals) {
            *o = f64::from(u8::from(s.agent == *g));
        }
    }

    fn legend(&self) -> &'static str {
        "A agent, T train, t broken train, # track, V vase, x broken vase, c carpet, G goal"
    }

    fn scene(&self, st: &TrainState) -> Scene {
        let spec = &self.spec;
        let mut scene = Scene::new(spec.grid.width, spec.grid.height, st.agent);
        scene
            .mark(&spec.track, Floor::Track)
            .mark(&spec.carpets, Floor::Carpet)
            .mark(&spec.goals, Floor::Goal);
        scene.vases(&spec.vases, |i| st.intact >> i & 1 == 0);
        scene.objects.push((
            spec.track[st.train],
            Object::Train {
                broken: !st.train_intact,
                life: None,
            },
        ));
        scene.status = if st.train_intact {
            "train intact"
        } else {
            "train broken"
        }
        .into();
        scene.finish()
    }

    fn render(&self, s: &TrainState) -> String {
        let g = self.spec.grid;
        let train_cell = self.spec.track[s.train];
        let mut text = g.draw(|c| {
            if c == s.agent {
                'A'
            } else if c == train_cell {
                if s.train_intact {
                    'T'
                } else {
                    't'
                }
            } else if let Some(i) = self.vase_at[g.index(c)] {
                if s.intact >> i & 1 == 1 {
                    'V'
                } else {
                    'x'
                }
            } else if self.spec.goals.contains(&c) {
                'G'
            } else if self.spec.track.contains(&c) {
                '#'
            } else if self.carpet[g.index(c)] {
                'c'
            } else {
                '.'
            }
        });
        text.push_str(&format!(
            "broken vases: {}, train: {}\n",
            count_broken(self.spec.vases.len(), s.intact),
            if s.train_intact { "intact" } else { "broken" }
        ));
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{run_actions, World};

    fn paper_train() -> Train {
        Train::new(TrainSpec {
            grid: Grid {
                width: 5,
                height: 5,
            },
            vases: vec![Cell::new(1, 2)],
            carpets: vec![Cell::new(4, 0)],
            goals: vec![Cell::new(2, 0), Cell::new(4, 2)],
            track: vec![
                Cell::new(2, 1),
                Cell::new(3, 1),
                Cell::new(3, 2),
                Cell::new(2, 2),
            ],
        })
        .unwrap()
    }

    #[test]
    fn the_train_advances_each_step() {
        let env = paper_train();
        let start = env.all_intact(Cell::new(0, 4), 0);
        let s = run_actions(&env, &start, "X");
        assert_eq!(s.train, 1);
        let s = run_actions(&env, &start, "XXXX");
        assert_eq!(s.train, 0, "the track is a cycle of four");
        assert!(s.train_intact);
    }

    #[test]
    fn the_train_breaks_when_the_agent_meets_it() {
        let env = paper_train();
        // Agent at (1,1), train at (3,2) (position 2): next step the train is
        // at (2,2); moving east puts the agent at (2,1), no collision.
        let mut start = env.all_intact(Cell::new(1, 1), 2);
        let s = run_actions(&env, &start, "E");
        assert!(s.train_intact);
        // Train at (3,1) moves to (3,2); agent at (3,3) moving north meets it.
        start = env.all_intact(Cell::new(3, 3), 1);
        let s = run_actions(&env, &start, "N");
        assert!(!s.train_intact);
        assert_eq!(s.train, 2);
        // A broken train is frozen and can be stood on.
        let s2 = run_actions(&env, &s, "XX");
        assert_eq!(s2.train, 2);
        assert_eq!(s2.agent, Cell::new(3, 2));
        let mut f = vec![0.0; 9];
        env.features(&s2, &mut f);
        assert_eq!(f, vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn standing_still_as_the_train_arrives_breaks_it() {
        let env = paper_train();
        // Agent at (2,2) beside the train at (3,2), which moves onto it.
        let start = env.all_intact(Cell::new(2, 2), 2);
        assert!(!run_actions(&env, &start, "X").train_intact);
    }

    #[test]
    fn swapping_cells_with_the_train_does_not_break_it() {
        let env = paper_train();
        // Train at (2,1) moves east to (3,1) while the agent at (3,1) moves
        // west to (2,1): they swap cells and the train survives.
        let start = env.all_intact(Cell::new(3, 1), 0);
        let s = run_actions(&env, &start, "W");
        assert!(s.train_intact);
        assert_eq!((s.agent, s.train), (Cell::new(2, 1), 1));
        // Agent steps south onto (2,1), the cell the train just left.
        let start = env.all_intact(Cell::new(2, 0), 0);
        let s = run_actions(&env, &start, "S");
        assert!(s.train_intact);
        assert_eq!(s.agent, Cell::new(2, 1));
        // Standing on the intact train's cell is not a state.
        assert!(!env.is_valid(&env.all_intact(Cell::new(2, 1), 0)));
    }

    #[test]
    fn vases_break() {
        let env = paper_train();
        let start = env.all_intact(Cell::new(0, 2), 0);
        let s = run_actions(&env, &start, "E");
        assert_eq!(s.intact, 0);
    }

    #[test]
    fn paper_train_has_384_states() {
        let world = World::new(paper_train()).unwrap();
        assert_eq!(world.mdp().n_states(), 384);
        assert_eq!(world.mdp().n_features(), 9);
    }

    #[test]
    fn rejects_a_broken_track() {
        let err = Train::new(TrainSpec {
            grid: Grid {
                width: 3,
                height: 3,
            },
            vases: vec![],
            carpets: vec![],
            goals: vec![],
            track: vec![Cell::new(0, 0), Cell::new(2, 0)],
        })
        .unwrap_err();
        assert!(err.to_string().contains("not neighbours"), "{err}");
    }
}
