"""Features from observations (obs_features=), and the one-hot default of a
Discrete observation space."""

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from rlsp.simulators import AttributeAdapter
from test_attribute_adapter import PlainGrid, reset_grid


def lake(**kwargs):
    env = gym.make("FrozenLake-v1", is_slippery=False, **kwargs)
    env.reset(seed=0)
    return env


def test_a_discrete_observation_space_defaults_to_one_hot():
    mdp = rlsp.TabularMdp.from_gymnasium(lake())
    assert mdp.feature_names == [f"obs_{k}" for k in range(16)]
    # a toy-text state is its observation: the identity
    np.testing.assert_array_equal(mdp.features, np.eye(16))
    # enumerated through step, state i is the snapshot's cell
    stepped = rlsp.TabularMdp.from_gymnasium(lake(), adapter=rlsp.simulators.ToyTextAdapter())
    order = stepped.simulator.snapshots
    np.testing.assert_array_equal(stepped.features, np.eye(16)[order])


def test_obs_features_equal_the_same_features_of_the_environment():
    by_obs = rlsp.TabularMdp.from_gymnasium(lake(), obs_features=lambda o: [o // 4, o % 4])
    by_env = rlsp.TabularMdp.from_gymnasium(lake(), lambda e: [e.unwrapped.s // 4, e.unwrapped.s % 4])
    np.testing.assert_array_equal(by_obs.features, by_env.features)
    # the attribute world: its observation is (x, y, switch, lamp)
    obs_mdp = rlsp.TabularMdp.from_gymnasium(reset_grid(), obs_features=lambda o: np.asarray(o, dtype=float))
    env_mdp = rlsp.TabularMdp.from_gymnasium(reset_grid(), lambda e: e.unwrapped._obs().astype(float))
    assert obs_mdp.n_states == env_mdp.n_states == 39
    np.testing.assert_array_equal(obs_mdp.features, env_mdp.features)
    # and each state's row is what the environment observes in it
    probe = reset_grid()
    for i in range(obs_mdp.n_states):
        obs_mdp.restore(probe, i)
        np.testing.assert_array_equal(obs_mdp.features[i], probe._obs())


def test_a_problem_takes_obs_features():
    env = lake()
    env.unwrapped.s = 2
    p = rlsp.Problem.from_gymnasium(env, obs_features=lambda o: [o // 4, o % 4], horizon=3, theta_spec=[0.0, 1.0])
    assert p.observed_state == 2
    np.testing.assert_array_equal(p.features[2], [0, 2])


def test_obs_features_refusals():
    with pytest.raises(rlsp.InvalidInputError, match="give features= .a callable of the environment. or obs_features= .* not both"):
        rlsp.TabularMdp.from_gymnasium(lake(), lambda e: [0.0], obs_features=lambda o: [0.0])
    with pytest.raises(rlsp.InvalidInputError, match="obs_features must be a callable obs_features.obs. -> .F., got list"):
        rlsp.TabularMdp.from_gymnasium(lake(), obs_features=[1.0])
    with pytest.raises(rlsp.InvalidInputError, match=r"obs_features\(obs\) returned 1 values in state 1 but 2 in state 0"):
        rlsp.TabularMdp.from_gymnasium(lake(), obs_features=lambda o: [0.0, 1.0] if o == 0 else [0.0])
    with pytest.raises(rlsp.InvalidInputError, match=r"obs_features\(obs\) failed in state 0 \(ZeroDivisionError"):
        rlsp.TabularMdp.from_gymnasium(reset_grid(), obs_features=lambda o: [1 / 0])
    # a Box observation space (PlainGrid's) has no default
    with pytest.raises(rlsp.InvalidInputError, match="MiniGrid and Discrete observation spaces alone have a default"):
        rlsp.TabularMdp.from_gymnasium(reset_grid())


@pytest.mark.parametrize("stepped", [False, True])
def test_observations_are_the_wrapped_environments(stepped):
    inner = gym.make("FrozenLake-v1", is_slippery=False)
    env = gym.wrappers.TransformObservation(inner, lambda o: (o // 4, o % 4), observation_space=gym.spaces.MultiDiscrete([4, 4]))
    env.reset(seed=0)
    options = {"adapter": rlsp.simulators.ToyTextAdapter()} if stepped else {}
    mdp = rlsp.TabularMdp.from_gymnasium(env, obs_features=lambda o: [o[0], o[1]], **options)
    for i, s in enumerate(mdp.simulator.snapshots):
        np.testing.assert_array_equal(mdp.features[i], divmod(s, 4))


class TwoSteps(AttributeAdapter):
    """An adapter of its own whose step takes each action twice: the
    enumeration's dynamics, which the observations must follow."""

    def step(self, env, action):
        env.unwrapped.step(action)
        _, _, terminated, _, _ = env.unwrapped.step(action)
        return bool(terminated)


class NoStep(AttributeAdapter):
    """Moves the agent itself, never calling the environment's step."""

    def step(self, env, action):
        u = env.unwrapped
        if action < 4:
            nxt = u.pos + u.directions[int(action)]
            if 0 <= nxt[0] < 4 and 0 <= nxt[1] < 3 and tuple(nxt) not in u.walls:
                u.pos = nxt
        return False


def test_obs_features_observe_through_the_adapters_own_step():
    of_obs = lambda o: np.asarray(o, dtype=np.float64)  # noqa: E731
    mdp = rlsp.TabularMdp.from_gymnasium(reset_grid(), obs_features=of_obs, adapter=TwoSteps())
    # East from the start is two cells east: (2, 0), its observation
    # (x, y, switch, lamp) = (2, 0, 0, 0).
    probe = reset_grid()
    start = mdp.state_index(probe)
    east = int(mdp.transitions.tocsr()[start * mdp.n_actions + 0].indices[0])
    np.testing.assert_array_equal(mdp.features[east], [2, 0, 0, 0])
    for i in range(mdp.n_states):
        mdp.restore(probe, i)
        # the observation of each state is the one the environment gives in
        # it (PlainGrid's observation is its state)
        np.testing.assert_array_equal(mdp.features[i], probe._obs())
    with pytest.raises(rlsp.InvalidInputError, match=r"the adapter's step of action 0 did not call env.unwrapped.step.*give features="):
        rlsp.TabularMdp.from_gymnasium(reset_grid(), obs_features=of_obs, adapter=NoStep())
    # the environment's own step is left as it was (no instance attribute)
    env = reset_grid()
    rlsp.TabularMdp.from_gymnasium(env, obs_features=of_obs, adapter=TwoSteps())
    assert "step" not in vars(env) and type(env).step is PlainGrid.step
