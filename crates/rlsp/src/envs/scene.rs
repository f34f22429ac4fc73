//! A state in drawable form, the same for every environment kind: what lies
//! on the floor, what stands in each cell, where the agent is and a status
//! line. Front ends draw it (Figure 2's grids); each environment describes
//! its own states through [`super::Environment::scene`].

use super::grid::{Cell, Direction};

/// A cell's background.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Floor {
    /// A carpet (room, train).
    Carpet,
    /// A goal cell.
    Goal,
    /// A cell of the train's track.
    Track,
}

/// What the agent carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Carried {
    /// An apple (apples).
    Apple,
    /// A battery (batteries).
    Battery,
}

/// Something standing in a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Object {
    /// A vase, intact or broken.
    Vase {
        /// Whether it is broken.
        broken: bool,
    },
    /// The train.
    Train {
        /// Whether it is broken (or, with batteries, dead).
        broken: bool,
        /// Its remaining life, where it has one.
        life: Option<usize>,
    },
    /// An apple tree.
    Tree {
        /// Whether it carries an apple.
        apple: bool,
    },
    /// The basket.
    Basket {
        /// Apples in it.
        count: usize,
    },
    /// A battery lying on the floor.
    Battery,
    /// The agent.
    Agent {
        /// Where it faces, where that matters.
        facing: Option<Direction>,
        /// What it carries.
        carrying: Option<Carried>,
    },
}

/// One state in drawable form.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Grid width in cells.
    pub width: usize,
    /// Grid height in cells.
    pub height: usize,
    /// Floor markings.
    pub floor: Vec<(Cell, Floor)>,
    /// Objects, the agent among them.
    pub objects: Vec<(Cell, Object)>,
    /// The agent's cell.
    pub agent: Cell,
    /// One line about what the grid does not show ("basket 2/10").
    pub status: String,
}

impl Scene {
    /// An empty scene of a grid with the agent at `agent`; the agent is
    /// added as an object by [`Scene::finish`] unless the environment added
    /// one (with a facing or a load).
    pub(crate) fn new(width: usize, height: usize, agent: Cell) -> Self {
        Self {
            width,
            height,
            floor: Vec::new(),
            objects: Vec::new(),
            agent,
            status: String::new(),
        }
    }

    /// Marks the floor of `cells` as `floor`.
    pub(crate) fn mark(&mut self, cells: &[Cell], floor: Floor) -> &mut Self {
        self.floor.extend(cells.iter().map(|&c| (c, floor)));
        self
    }

    /// Places vase `i` at `cells[i]`, broken where `broken(i)`.
    pub(crate) fn vases(&mut self, cells: &[Cell], broken: impl Fn(usize) -> bool) {
        for (i, &c) in cells.iter().enumerate() {
            self.objects.push((c, Object::Vase { broken: broken(i) }));
        }
    }

    /// Adds the plain agent if no agent object was added.
    pub(crate) fn finish(mut self) -> Self {
        if !self
            .objects
            .iter()
            .any(|(_, o)| matches!(o, Object::Agent { .. }))
        {
            self.objects.push((
                self.agent,
                Object::Agent {
                    facing: None,
                    carrying: None,
                },
            ));
        }
        self
    }
}
