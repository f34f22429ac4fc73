//! Batteries (deterministic): a train runs while it has life; the agent can
//! carry batteries to it.

use super::codec::MixedRadix;
use super::grid::{Cell, Direction, Grid};
use super::room::{check_cells, check_grid, check_object_count, MOVE_ACTIONS};
use super::scene::{Carried, Floor, Object, Scene};
use super::train::check_track;
use super::{Environment, FeatureMeaning};
use crate::error::{Result, RlspError};

/// The layout of a batteries world.
#[derive(Clone, Debug, PartialEq)]
pub struct BatteriesSpec {
    /// Grid size.
    pub grid: Grid,
    /// Battery cells, in state-variable order (not on the track).
    pub batteries: Vec<Cell>,
    /// Goal cells, one indicator feature each.
    pub goals: Vec<Cell>,
    /// The train's track, a cycle in travel order.
    pub track: Vec<Cell>,
    /// Life a delivered battery gives the train (10 in the paper); states hold
    /// lives `0..life`.
    pub life: usize,
}

/// A batteries state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatteriesState {
    /// The agent's cell.
    pub agent: Cell,
    /// Train position (index into the track).
    pub train: usize,
    /// Remaining train life; the train moves while it is positive.
    pub life: usize,
    /// Bit `i` set when battery `i` is still at its cell.
    pub present: u64,
    /// Whether the agent carries a battery.
    pub carrying: bool,
}

/// The batteries environment.
#[derive(Clone, Debug)]
pub struct Batteries {
    spec: BatteriesSpec,
    battery_at: Vec<Option<usize>>,
    /// Numbers (agent cell, train position, life left, batteries present,
    /// carrying).
    codec: MixedRadix<5>,
}

impl Batteries {
    /// Builds a batteries world from its layout.
    ///
    /// # Errors
    /// [`RlspError::InvalidSpec`] for cells outside the grid, a track that is
    /// not a cycle, a battery on the track, a life of zero or more than 20
    /// batteries.
    pub(crate) fn new(spec: BatteriesSpec) -> Result<Self> {
        let kind = "batteries";
        check_grid(kind, spec.grid)?;
        check_cells(kind, spec.grid, "battery", &spec.batteries)?;
        check_cells(kind, spec.grid, "goal", &spec.goals)?;
        check_track(kind, spec.grid, &spec.track)?;
        check_object_count(kind, "batteries", spec.batteries.len())?;
        if let Some(b) = spec.batteries.iter().find(|b| spec.track.contains(b)) {
            return Err(RlspError::InvalidSpec {
                env: kind,
                reason: format!("battery {b} lies on the track"),
            });
        }
        if spec.life == 0 {
            return Err(RlspError::InvalidSpec {
                env: kind,
                reason: "train life must be at least 1".into(),
            });
        }
        let g = spec.grid;
        let codec = MixedRadix::new(
            kind,
            [
                g.n_cells(),
                spec.track.len(),
                spec.life,
                1 << spec.batteries.len(),
                2,
            ],
        )?;
        let mut battery_at = vec![None; g.n_cells()];
        for (i, b) in spec.batteries.iter().enumerate() {
            battery_at[g.index(*b)] = Some(i);
        }
        Ok(Self {
            spec,
            battery_at,
            codec,
        })
    }

    /// The layout.
    pub(crate) fn spec(&self) -> &BatteriesSpec {
        &self.spec
    }

    /// Every battery present, agent not carrying.
    pub(crate) fn all_present(&self, agent: Cell, train: usize, life: usize) -> BatteriesState {
        BatteriesState {
            agent,
            train,
            life,
            present: (1u64 << self.spec.batteries.len()) - 1,
            carrying: false,
        }
    }

    fn battery_here(&self, s: &BatteriesState, c: Cell) -> bool {
        self.battery_at[self.spec.grid.index(c)].is_some_and(|i| s.present >> i & 1 == 1)
    }
}

impl Environment for Batteries {
    type State = BatteriesState;

    fn kind(&self) -> &'static str {
        "batteries"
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

    fn encode_raw(&self, s: &BatteriesState) -> Option<usize> {
        let g = self.spec.grid;
        if !g.contains(s.agent) {
            return None;
        }
        self.codec.encode([
            g.index(s.agent),
            s.train,
            s.life,
            usize::try_from(s.present).ok()?,
            usize::from(s.carrying),
        ])
    }

    fn decode_raw(&self, raw: usize) -> BatteriesState {
        let [agent, train, life, present, carrying] = self.codec.decode(raw);
        BatteriesState {
            agent: self.spec.grid.cell(agent),
            train,
            life,
            present: present as u64,
            carrying: carrying == 1,
        }
    }

    fn is_valid(&self, s: &BatteriesState) -> bool {
        s.carrying || !self.battery_here(s, s.agent)
    }

    fn step(&self, s: &BatteriesState, action: usize, out: &mut Vec<(BatteriesState, f64)>) {
        let dir = Direction::from_index(action).expect("batteries has five actions");
        let mut next = *s;
        // (1) move.
        next.agent = self.spec.grid.step(s.agent, dir);
        // (2) deliver, comparing with the train's cell before it moves.
        let mut life = s.life;
        if next.carrying && next.agent == self.spec.track[s.train] {
            life = self.spec.life;
            next.carrying = false;
        }
        // (3) the train runs while it has life.
        if life > 0 {
            next.train = (s.train + 1) % self.spec.track.len();
            life -= 1;
        }
        next.life = life;
        // (4) pick up, only if the agent had empty hands at the start.
        if !s.carrying {
            if let Some(i) = self.battery_at[self.spec.grid.index(next.agent)] {
                if s.present >> i & 1 == 1 {
                    next.present &= !(1 << i);
                    next.carrying = true;
                }
            }
        }
        out.push((next, 1.0));
    }

    fn feature_names(&self) -> Vec<String> {
        let mut names = vec!["batteries_present".to_string(), "train_dead".to_string()];
        names.extend(self.spec.track.iter().map(|c| format!("train_at{c}")));
        names.extend(self.spec.goals.iter().map(|g| format!("at_goal{g}")));
        names
    }

    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        let mut words = vec![
            match self.spec.batteries.len() {
                1 => FeatureMeaning::Holds("the battery is still in its place".into()),
                _ => FeatureMeaning::Counts("batteries still in their places".into()),
            },
            FeatureMeaning::Holds("the train has run out of power".into()),
        ];
        words.extend(FeatureMeaning::track_and_goals(
            &self.spec.track,
            &self.spec.goals,
        ));
        words
    }

    fn features(&self, s: &BatteriesState, out: &mut [f64]) {
        let len = self.spec.track.len();
        out.fill(0.0);
        out[0] = f64::from(s.present.count_ones());
        out[1] = f64::from(u8::from(s.life == 0));
        out[2 + s.train] = 1.0;
        for (o, g) in out[2 + len..].iter_mut().zip(&self.spec.goals) {
            *o = f64::from(u8::from(s.agent == *g));
        }
    }

    fn legend(&self) -> &'static str {
        "A agent, a agent carrying, T train, # track, b battery, G goal"
    }

    fn scene(&self, st: &BatteriesState) -> Scene {
        let spec = &self.spec;
        let mut scene = Scene::new(spec.grid.width, spec.grid.height, st.agent);
        scene
            .mark(&spec.track, Floor::Track)
            .mark(&spec.goals, Floor::Goal);
        for (i, &c) in spec.batteries.iter().enumerate() {
            if st.present >> i & 1 == 1 {
                scene.objects.push((c, Object::Battery));
            }
        }
        scene.objects.push((
            spec.track[st.train],
            Object::Train {
                broken: st.life == 0,
                life: Some(st.life),
            },
        ));
        scene.objects.push((
            st.agent,
            Object::Agent {
                facing: None,
                carrying: st.carrying.then_some(Carried::Battery),
            },
        ));
        scene.status = format!(
            "train life {}{}",
            st.life,
            if st.carrying {
                ", carrying a battery"
            } else {
                ""
            }
        );
        scene.finish()
    }

    fn render(&self, s: &BatteriesState) -> String {
        let g = self.spec.grid;
        let train_cell = self.spec.track[s.train];
        let mut text = g.draw(|c| {
            if c == s.agent {
                if s.carrying {
                    'a'
                } else {
                    'A'
                }
            } else if c == train_cell {
                'T'
            } else if self.battery_here(s, c) {
                'b'
            } else if self.spec.goals.contains(&c) {
                'G'
            } else if self.spec.track.contains(&c) {
                '#'
            } else {
                '.'
            }
        });
        text.push_str(&format!(
            "train life: {}, carrying: {}\n",
            s.life,
            if s.carrying { "yes" } else { "no" }
        ));
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{run_actions, World};

    fn paper_batteries() -> Batteries {
        Batteries::new(BatteriesSpec {
            grid: Grid {
                width: 5,
                height: 5,
            },
            batteries: vec![Cell::new(0, 0), Cell::new(4, 4)],
            goals: vec![Cell::new(2, 0), Cell::new(4, 2)],
            track: vec![
                Cell::new(2, 1),
                Cell::new(3, 1),
                Cell::new(3, 2),
                Cell::new(2, 2),
            ],
            life: 10,
        })
        .unwrap()
    }

    #[test]
    fn paper_batteries_has_7840_states() {
        let world = World::new(paper_batteries()).unwrap();
        assert_eq!(world.mdp().n_states(), 7840);
        assert_eq!(world.mdp().n_features(), 8);
    }

    #[test]
    fn the_train_runs_down_and_stops_at_zero() {
        let env = paper_batteries();
        let s = env.all_present(Cell::new(4, 0), 0, 2);
        let t = run_actions(&env, &s, "X");
        assert_eq!((t.train, t.life), (1, 1));
        let t = run_actions(&env, &s, "XX");
        assert_eq!((t.train, t.life), (2, 0));
        let t = run_actions(&env, &s, "XXXX");
        assert_eq!((t.train, t.life), (2, 0), "a dead train stays put");
        let mut f = vec![0.0; 8];
        env.features(&t, &mut f);
        assert_eq!(f, vec![2.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn picking_up_and_delivering_resets_life_to_ten() {
        let env = paper_batteries();
        // Agent at (1,0) steps west onto the battery (0,0) and takes it.
        let s = env.all_present(Cell::new(1, 0), 0, 0);
        let t = run_actions(&env, &s, "W");
        assert!(t.carrying);
        assert_eq!(t.present, 0b10);
        // Walking back east and down to the dead train at (3,2): (1,0) (2,0)
        // (3,0)... deliver by entering the train's cell.
        let dead = BatteriesState {
            agent: Cell::new(3, 3),
            train: 2,
            life: 0,
            present: 0b10,
            carrying: true,
        };
        let t = run_actions(&env, &dead, "N");
        assert!(!t.carrying);
        assert_eq!(
            (t.life, t.train),
            (9, 3),
            "life 10, then one step of travel"
        );
    }

    #[test]
    fn delivery_compares_with_the_train_before_it_moves() {
        let env = paper_batteries();
        // Train at (2,1) with life 5 moves to (3,1); the agent enters (3,1).
        let s = BatteriesState {
            agent: Cell::new(4, 1),
            train: 0,
            life: 5,
            present: 0b10,
            carrying: true,
        };
        let t = run_actions(&env, &s, "W");
        assert!(
            t.carrying,
            "entering the cell the train moves into does not deliver"
        );
        assert_eq!((t.train, t.life), (1, 4));
    }

    #[test]
    fn a_carrying_agent_walks_over_batteries() {
        let env = paper_batteries();
        let s = BatteriesState {
            agent: Cell::new(1, 0),
            train: 0,
            life: 0,
            present: 0b01,
            carrying: true,
        };
        let t = run_actions(&env, &s, "W");
        assert_eq!((t.present, t.carrying), (0b01, true));
        let t = run_actions(&env, &s, "WE");
        assert_eq!(t.agent, Cell::new(1, 0));
        assert_eq!(t.present, 0b01);
    }
}
