"""A seals tabular environment end to end: CliffWorld as an MDP, Alice
starting from its initial-state distribution, RLSP inferring what she
wanted from where she ended."""

import numpy as np
import pytest
import rlsp

cliff_world = pytest.importorskip("seals.diagnostics.cliff_world")


def test_cliff_world_end_to_end():
    env = cliff_world.CliffWorldEnv(width=7, height=4, horizon=9, use_xy_obs=False)
    mdp = rlsp.TabularMdp.from_seals(env)
    n = env.transition_matrix.shape[0]
    assert (mdp.n_states, mdp.n_actions, mdp.n_features) == (n, 4, n)
    np.testing.assert_array_equal(mdp.transitions.toarray(), env.transition_matrix.reshape(n * 4, n))
    # One-hot observations: theta is a reward per state, so seals' reward
    # is theta_true.
    theta_true = env.reward_matrix.astype(float)
    goal = int(np.argmax(theta_true))
    start = env.initial_state_dist / env.initial_state_dist.sum()
    problem = rlsp.Problem(mdp, observed_state=goal, horizon=env.horizon, theta_spec=np.zeros(n),
                           theta_true=theta_true, initial_state=start, name="seals/CliffWorld")
    assert problem.initial_state is None
    result = problem.infer(steps=200)
    # Ending at the goal is best explained by a reward for being there.
    assert int(np.argmax(result.theta)) == goal
    assert result.theta[goal] > 0.1
    rlsp_score = problem.evaluate(method="rlsp", steps=200).score
    spec_score = problem.evaluate(method="spec").score
    assert rlsp_score > spec_score
    assert rlsp_score == pytest.approx(1.0, abs=1e-9)


def test_model_mdps_use_their_feature_matrix():
    risky = pytest.importorskip("seals.diagnostics.risky_path")
    env = risky.RiskyPathEnv()
    mdp = rlsp.TabularMdp.from_seals(env)
    assert mdp.n_states == env.transition_matrix.shape[0]
    np.testing.assert_array_equal(mdp.features, env.feature_matrix)


def test_to_seals_round_trips_through_from_seals():
    import gymnasium as gym
    from seals.base_envs import TabularModelPOMDP

    env = gym.make("FrozenLake-v1", is_slippery=True)
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [e.unwrapped.s // 4, e.unwrapped.s % 4])
    reward = mdp.reward(np.array([1.0, 0.5]))
    start = np.asarray(env.unwrapped.initial_state_distrib, dtype=float)
    pomdp = mdp.to_seals(reward, 8, initial_state_dist=start)
    assert isinstance(pomdp, TabularModelPOMDP)
    assert pomdp.horizon == 8
    np.testing.assert_array_equal(pomdp.reward_matrix, reward)
    np.testing.assert_array_equal(pomdp.initial_state_dist, start)
    back = rlsp.TabularMdp.from_seals(pomdp, feature_names=mdp.feature_names)
    assert (back.n_states, back.n_actions, back.n_features) == (16, 4, 2)
    assert (back.transitions != mdp.transitions).nnz == 0
    np.testing.assert_array_equal(back.features, mdp.features)
    # seals' own environment steps it: from the start, whatever the slip,
    # the next state is one the table allows
    pomdp.reset(seed=0)
    obs, r, terminated, truncated, _ = pomdp.step(2)
    assert obs.shape == (2,) and not truncated
    # a seals env made by seals round-trips too
    cliff = cliff_world.CliffWorldEnv(width=5, height=3, horizon=6, use_xy_obs=False)
    m = rlsp.TabularMdp.from_seals(cliff)
    again = m.to_seals(cliff.reward_matrix, cliff.horizon, cliff.initial_state_dist)
    np.testing.assert_array_equal(again.transition_matrix, cliff.transition_matrix)
    np.testing.assert_array_equal(again.observation_matrix, cliff.observation_matrix)
    # an MDP made from no simulator records no start: the default is uniform
    np.testing.assert_allclose(m.to_seals(np.zeros(m.n_states), None).initial_state_dist, np.full(m.n_states, 1 / m.n_states))


def test_to_seals_starts_where_the_environment_resets():
    import gymnasium as gym

    # A published table: its initial distribution (CliffWalking starts at
    # 36, not state 0).
    cliff = rlsp.TabularMdp.from_gymnasium(gym.make("CliffWalking-v1"))
    start = cliff.to_seals(np.zeros(cliff.n_states), 10).initial_state_dist
    assert start.shape == (cliff.n_states,)
    assert start[36] == 1.0 and start.sum() == 1.0
    # An enumerated MDP: uniform over the reset states it was made from,
    # the state of a mid-episode s_0 not among them.
    env = gym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    env.step(2)
    lake = rlsp.TabularMdp.from_gymnasium(env, adapter=rlsp.simulators.ToyTextAdapter())
    start = lake.to_seals(np.zeros(lake.n_states), 10).initial_state_dist
    reset = lake.simulator.reset_states
    assert len(reset) == 1 and start[reset[0]] == 1.0
    assert start[lake.state_index(env)] == 0.0


@pytest.mark.parametrize(
    "args,message",
    [
        ((np.zeros(3), 5), r"reward must be \[S\], \[S, A\] or \[S, A, S\] = \[16\], \[16, 4\] or \[16, 4, 16\], got shape \(3,\)"),
        ((["a"] * 16, 5), "reward must be numbers"),
        ((np.full(16, np.nan), 5), "reward must be finite, got nan"),
        ((np.zeros(16), 0), r"horizon must be an integer >= 1 \(or None: no limit\), got 0"),
        ((np.zeros(16), -1), "horizon must be an integer >= 1"),
        ((np.zeros(16), 2**70), "horizon must be an integer >= 1"),
        ((np.zeros(16), 2.5), "horizon must be an integer >= 1"),
        ((np.zeros(16), True), "horizon must be an integer >= 1"),
        ((np.zeros(16), 5, np.ones(16)), "initial_state_dist must be non-negative and sum to 1, got sum 16.0"),
        ((np.zeros(16), 5, np.ones(3)), r"initial_state_dist must be \[S\] = \[16\], got shape \(3,\)"),
        ((np.zeros(16), 5, "uniform"), "initial_state_dist must be 16 probabilities"),
    ],
)
def test_to_seals_refuses_bad_arguments(args, message):
    import gymnasium as gym

    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(e.unwrapped.s)])
    with pytest.raises(rlsp.InvalidInputError, match=message):
        mdp.to_seals(*args)


def test_to_seals_refuses_what_does_not_fit_the_memory_budget():
    import gymnasium as gym

    env = gym.make("FrozenLake-v1")
    env.reset(seed=0)
    mdp = rlsp.TabularMdp.from_gymnasium(env, lambda e: [float(e.unwrapped.s)])
    before = rlsp.max_memory()
    rlsp.set_max_memory(1000)
    try:
        # 8 * 16 * 4 * 16 = 8,192 bytes
        with pytest.raises(rlsp.MemoryBudgetError, match="8,192 bytes, over the memory budget of 1,000"):
            mdp.to_seals(np.zeros(16), 5)
    finally:
        rlsp.set_max_memory(before)
