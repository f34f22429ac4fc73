//! What an RLSP problem is: a world (any [`ProblemWorld`]), Alice's start
//! distribution, horizon and temperature, the observed state, and the
//! specified and true rewards. The built-in problems are in
//! [`crate::problems`] and [`crate::families`].

use crate::envs::{Cell, Environment, FeatureMeaning, Room, RoomSpec, Scene, World};
use crate::error::{Result, RlspError};
use crate::inference::Initial;
use crate::mdp::TabularMdp;
use std::any::Any;
use std::sync::Arc;

/// The world a [`Problem`] lives in: its MDP, and what front ends draw.
///
/// Implemented by every compiled environment ([`World`]) and by
/// [`TabularWorld`], a bare MDP a user built. A new environment kind
/// implements [`Environment`] and gets this trait through `World<E>`.
pub trait ProblemWorld: std::fmt::Debug + Send + Sync + 'static {
    /// The compiled MDP.
    fn mdp(&self) -> &TabularMdp;

    /// The compiled MDP, shared (for an [`crate::InferenceProblem`] that owns it).
    fn shared_mdp(&self) -> Arc<TabularMdp>;

    /// The environment kind ("room", "train", "apples", "batteries", or
    /// "tabular" for a user's MDP).
    fn kind(&self) -> &str;

    /// Names of the actions, in index order.
    fn action_names(&self) -> Vec<String>;

    /// What each feature is, in words a person reads, in feature order;
    /// empty (the default) when the world knows no more of its features
    /// than their names (see [`crate::queries::words`]).
    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        Vec::new()
    }

    /// State `s` drawn as text, or `None` for a world without a picture.
    ///
    /// # Panics
    /// If `s` is not a state index.
    fn render(&self, s: usize) -> Option<String>;

    /// The legend of [`ProblemWorld::render`]'s characters, or `None`.
    fn legend(&self) -> Option<&'static str>;

    /// State `s` in drawable form (Figure 2's grids), or `None` for a world
    /// without a picture.
    ///
    /// # Panics
    /// If `s` is not a state index.
    fn scene(&self, s: usize) -> Option<Scene>;

    /// The concrete world, for front ends that need its own type.
    fn as_any(&self) -> &dyn Any;
}

impl<E> ProblemWorld for World<E>
where
    E: Environment + std::fmt::Debug + Send + Sync + 'static,
    E::State: Send + Sync,
{
    fn mdp(&self) -> &TabularMdp {
        World::mdp(self)
    }
    fn shared_mdp(&self) -> Arc<TabularMdp> {
        World::shared_mdp(self)
    }
    fn kind(&self) -> &str {
        self.env().kind()
    }
    fn action_names(&self) -> Vec<String> {
        self.env()
            .action_names()
            .iter()
            .map(|a| a.to_string())
            .collect()
    }
    fn feature_meanings(&self) -> Vec<FeatureMeaning> {
        self.env().feature_meanings()
    }
    fn render(&self, s: usize) -> Option<String> {
        Some(World::render(self, s))
    }
    fn legend(&self) -> Option<&'static str> {
        Some(self.env().legend())
    }
    fn scene(&self, s: usize) -> Option<Scene> {
        Some(World::scene(self, s))
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// A user's MDP with no environment behind it: actions are named `a0`,
/// `a1`, ... and states are not drawn.
#[derive(Clone, Debug)]
pub struct TabularWorld {
    mdp: Arc<TabularMdp>,
}

impl TabularWorld {
    /// Wraps an MDP.
    pub fn new(mdp: impl Into<Arc<TabularMdp>>) -> Self {
        Self { mdp: mdp.into() }
    }
}

impl ProblemWorld for TabularWorld {
    fn mdp(&self) -> &TabularMdp {
        &self.mdp
    }
    fn shared_mdp(&self) -> Arc<TabularMdp> {
        Arc::clone(&self.mdp)
    }
    fn kind(&self) -> &str {
        "tabular"
    }
    fn action_names(&self) -> Vec<String> {
        (0..self.mdp.n_actions()).map(|a| format!("a{a}")).collect()
    }
    fn render(&self, _s: usize) -> Option<String> {
        None
    }
    fn legend(&self) -> Option<&'static str> {
        None
    }
    fn scene(&self, _s: usize) -> Option<Scene> {
        None
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// An RLSP problem: a world, Alice's start distribution, horizon and
/// temperature, the observed state, and the specified and true rewards.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Problem name ("room/default").
    pub name: String,
    /// The world: a compiled environment or a user's MDP.
    pub world: Arc<dyn ProblemWorld>,
    /// Alice's start distribution over s_{-T}: a known state for the paper's
    /// problems.
    pub start: Initial,
    /// The state the robot observes, s_0.
    pub observed_state: usize,
    /// The designer's reward, theta_spec.
    pub theta_spec: Vec<f64>,
    /// The true reward used for evaluation, theta_true, if known.
    pub theta_true: Option<Vec<f64>>,
    /// Number of actions Alice took, H_A.
    pub horizon: usize,
    /// Alice's Boltzmann temperature (1 in the paper).
    pub temperature: f64,
}

impl Problem {
    /// A problem on any world, with every field checked against its MDP.
    ///
    /// # Errors
    /// A state out of range, a theta of the wrong length or not finite, a
    /// bad start distribution, a horizon above
    /// [`crate::planning::MAX_HORIZON`], or a temperature that is not
    /// positive and finite.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: impl Into<String>,
        world: Arc<dyn ProblemWorld>,
        start: Initial,
        observed_state: usize,
        theta_spec: Vec<f64>,
        theta_true: Option<Vec<f64>>,
        horizon: usize,
        temperature: f64,
    ) -> Result<Self> {
        let mdp = world.mdp();
        mdp.check_state("observed state", observed_state)?;
        start.log_probabilities(mdp.n_states())?;
        mdp.check_theta(&theta_spec)?;
        if let Some(t) = &theta_true {
            mdp.check_theta(t)?;
        }
        crate::inference::check_likelihood_settings(horizon, temperature)?;
        Ok(Self {
            name: name.into(),
            world,
            start,
            observed_state,
            theta_spec,
            theta_true,
            horizon,
            temperature,
        })
    }

    /// The compiled MDP.
    pub fn mdp(&self) -> &TabularMdp {
        self.world.mdp()
    }

    /// Alice's start state s_{-T} when the start distribution is a known
    /// state.
    pub fn initial_state(&self) -> Option<usize> {
        match self.start {
            Initial::Known(s) => Some(s),
            _ => None,
        }
    }

    /// theta_true, or an error saying that evaluation needs it.
    ///
    /// # Errors
    /// [`RlspError::MissingTrueReward`] if the problem has none.
    pub fn true_theta(&self) -> Result<&[f64]> {
        self.theta_true
            .as_deref()
            .ok_or_else(|| RlspError::MissingTrueReward {
                problem: self.name.clone(),
            })
    }

    /// The compiled environment of type `E`, if the world is one.
    pub(crate) fn world_as<E: Environment + 'static>(&self) -> Option<&World<E>> {
        self.world.as_any().downcast_ref::<World<E>>()
    }
}

/// The index of a built-in problem's state, which is valid by construction.
pub(crate) fn locate<E: Environment>(world: &World<E>, what: &str, s: &E::State) -> usize {
    world
        .index_of(s)
        .unwrap_or_else(|| panic!("built-in {what} {s:?} is not a valid state"))
}

/// Shorthand for a cell in the problem tables.
pub(crate) const fn c(x: usize, y: usize) -> Cell {
    Cell::new(x, y)
}

/// A room problem with every vase intact in s_{-T} and s_0.
pub(crate) fn room(
    name: &str,
    spec: RoomSpec,
    (start, observed): (Cell, Cell),
    theta_spec: Vec<f64>,
    theta_true: Vec<f64>,
    horizon: usize,
) -> Result<Problem> {
    let world = World::new(Room::new(spec)?)?;
    let initial_state = locate(&world, "s_-T", &world.env().all_intact(start));
    let observed_state = locate(&world, "s_0", &world.env().all_intact(observed));
    Ok(Problem {
        name: name.into(),
        world: Arc::new(world),
        start: Initial::Known(initial_state),
        observed_state,
        theta_spec,
        theta_true: Some(theta_true),
        horizon,
        temperature: 1.0,
    })
}
