"""The user's wrapper stack around a simulator: its state copied and put
back (never aliased) around the enumeration, RewardWrapper anywhere in
it, and rollouts stepped through it."""

import gymnasium as gym
import numpy as np
import pytest

import rlsp
from rlsp.simulators import RewardWrapper, rollout_return


def lake(**kwargs):
    env = gym.make("FrozenLake-v1", is_slippery=False, **kwargs)
    env.reset(seed=0)
    return env


def cell(env):
    row, col = divmod(int(env.unwrapped.s), 4)
    return [row / 3.0, col / 3.0]


class Reversed(gym.ActionWrapper):
    """FrozenLake's actions the other way round: 0 left <-> 3 up, 1 down
    <-> 2 right."""

    def action(self, action):
        return 3 - int(action)


class Shifted(gym.ActionWrapper):
    """Action a is the lake's a + 1 (mod 4): 0 -> down, 1 -> right."""

    def action(self, action):
        return (int(action) + 1) % 4


class Log(gym.Wrapper):
    """A wrapper with state of its own, changed in place: a list of the
    seeds it was reset with and a dict counting steps."""

    def __init__(self, env):
        super().__init__(env)
        self.seeds = []
        self.counts = {"steps": 0}

    def reset(self, *, seed=None, options=None):
        self.seeds.append(seed)
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        self.counts["steps"] += 1
        return self.env.step(action)


# The wrappers' state.


def test_a_wrappers_state_changed_in_place_is_put_back_as_a_copy():
    env = Log(lake())
    env.reset(seed=7)
    env.step(2)
    seeds, counts = env.seeds, env.counts
    rlsp.TabularMdp.from_gymnasium(env, cell, adapter=rlsp.simulators.ToyTextAdapter(), reset_seeds=[0, 1, 2])
    # the enumeration's resets appended to the list in place; it is back as
    # it was
    assert env.seeds == [7] and env.counts == {"steps": 1}
    # as copies: what the enumeration did to the objects it replaced does
    # not reach them, and stepping on does not reach the saved state
    assert seeds == [7, 0, 1, 2] and env.seeds is not seeds
    env.step(2)
    assert env.counts == {"steps": 2} and counts == {"steps": 1}


def test_a_running_observation_mean_is_left_as_it_was():
    inner = gym.wrappers.TransformObservation(
        gym.make("FrozenLake-v1", is_slippery=False), lambda o: np.array([o], dtype=np.float64),
        observation_space=gym.spaces.Box(0, 15, (1,)))
    env = gym.wrappers.NormalizeObservation(inner)
    env.reset(seed=0)
    env.step(2)
    rms = env.get_wrapper_attr("obs_rms")
    before = (rms.count, rms.mean.copy(), rms.var.copy())
    p = rlsp.Problem.from_gymnasium(env, cell, adapter=rlsp.simulators.ToyTextAdapter(), reset_seeds=[0, 1],
                                    horizon=2, theta_spec=[0.0, 0.0])
    after = env.get_wrapper_attr("obs_rms")
    # Four resets (two to enumerate, two for the start) updated the running
    # mean in place; it is back, count, mean and variance.
    assert (after.count, after.mean.tolist(), after.var.tolist()) == (before[0], before[1].tolist(), before[2].tolist())
    assert p.observed_state == p.mdp.state_index(env)


def test_a_time_limits_count_is_put_back_after_each_use():
    env = lake(max_episode_steps=3)
    env.step(2)  # one of the three
    p = rlsp.Problem.from_gymnasium(env, cell, horizon=2, theta_spec=[0.0, 1.0], theta_true=[0.0, 1.0])
    rollout_return(env, p, np.full((2, p.mdp.n_states, 4), 0.25), episodes=5)
    # two more steps, the second truncated
    assert [env.step(0)[3] for _ in range(2)] == [False, True]


# RewardWrapper in any order of the stack.


@pytest.fixture(scope="module")
def mdp():
    return rlsp.TabularMdp.from_gymnasium(lake(), cell)


@pytest.mark.parametrize("order", ["under an ActionWrapper", "over an ActionWrapper", "under a TimeLimit"])
def test_reward_wrapper_anywhere_in_the_stack(mdp, order):
    reward = np.arange(mdp.n_states, dtype=float)
    if order == "under an ActionWrapper":
        env = Reversed(RewardWrapper(lake(), mdp, reward=reward))
    elif order == "over an ActionWrapper":
        env = RewardWrapper(Reversed(lake()), mdp, reward=reward)
    else:
        env = gym.wrappers.TimeLimit(RewardWrapper(lake(), mdp, reward=reward), max_episode_steps=5)
    _, info = env.reset(seed=0)
    assert info["rlsp_state"] == mdp.state_index(env) == 0
    # Reversed: 1 is right; else 2 is right. Either way the lake's cell 1.
    action = 2 if order == "under a TimeLimit" else 1
    _, r, terminated, _, info = env.step(action)
    assert env.unwrapped.s == 1 and info["rlsp_state"] == mdp.state_index(env) == 1
    assert r == reward[1] and not terminated
    mdp.restore(env, 14)
    assert env.unwrapped.s == 14 and mdp.state_index(env) == 14


def test_an_mdp_of_some_actions_under_a_remapping_wrapper():
    # The MDP holds down and right (1, 2). Shifted makes the agent's 0 and
    # 1 the lake's down and right: allowed, though not the MDP's values.
    some = rlsp.TabularMdp.from_gymnasium(lake(), cell, adapter=rlsp.simulators.ToyTextAdapter([1, 2]))
    env = RewardWrapper(Shifted(lake()), some, theta=[1.0, 1.0])
    env.reset(seed=0)
    _, r, _, _, info = env.step(1)  # right
    assert env.unwrapped.s == 1 and info["rlsp_state"] == some.state_index(env)
    assert r == pytest.approx(1.0 / 3.0)
    # What reaches the lake is the ActionWrapper's to choose: Shifted's 3
    # is the lake's left (0), an action the MDP lacks, into cell 0, a state
    # it holds (a state it did not hold would be UnknownStateError).
    _, _, _, _, info = env.step(3)
    assert env.unwrapped.s == 0 and info["rlsp_state"] == some.state_index(env)
    # without a remapping wrapper, the MDP's actions are checked as before
    plain = RewardWrapper(lake(), some, theta=[1.0, 1.0])
    plain.reset(seed=0)
    with pytest.raises(rlsp.InvalidInputError, match=r"action 0 is not one of the MDP's actions \[1, 2\]"):
        plain.step(0)
    # restrict_actions would pass the MDP's values into the remapping
    with pytest.raises(rlsp.InvalidInputError,
                       match=r"restrict_actions=True .* which the Shifted inside this wrapper would change; wrap the "
                             "environment in the RewardWrapper first"):
        RewardWrapper(Shifted(lake()), some, theta=[1.0, 1.0], restrict_actions=True)
    # and with the ActionWrapper outside, it works
    outside = Shifted(RewardWrapper(lake(), some, theta=[1.0, 1.0], restrict_actions=True))
    outside.reset(seed=0)
    _, r, _, _, _ = outside.step(0)  # Shifted: 1, the MDP's action 1: right
    assert outside.unwrapped.s == 1 and r == pytest.approx(1.0 / 3.0)


# Rollouts through the wrappers.


def rightwards(p, horizon=3):
    """Always the lake's "right" (2)."""
    policy = np.zeros((horizon, p.mdp.n_states, p.mdp.n_actions))
    policy[:, :, 2] = 1.0
    return policy


def test_rollouts_step_through_the_users_wrappers():
    bare = lake()
    p = rlsp.Problem.from_gymnasium(bare, cell, horizon=3, theta_spec=[0.0, 1.0], theta_true=[0.0, 1.0])
    policy = rightwards(p)
    # Bare: right three times, cells 0, 1, 2, 3: columns 0 + 1/3 + 2/3 + 1.
    mean, se = rollout_return(bare, p, policy, episodes=3, living_reward=0.0)
    assert mean == pytest.approx(2.0) and se == 0.0
    # Reversed turns right into down: cells 0, 4, 8, 12 (a hole, which
    # absorbs), all in column 0.
    wrapped = Reversed(lake())
    mean, _ = rollout_return(wrapped, p, policy, episodes=3, living_reward=0.0)
    assert mean == 0.0
    # The wrapped environment is left in s_0 (the cell it was in).
    assert wrapped.unwrapped.s == 0
    # A TimeLimit's truncation never ends a rollout: a 1-step limit gives
    # the bare return.
    limited = lake(max_episode_steps=1)
    mean, _ = rollout_return(limited, p, policy, episodes=3, living_reward=0.0)
    assert mean == pytest.approx(2.0)


def test_rollouts_count_the_wrappers_steps_and_put_them_back():
    env = Log(lake())
    env.reset(seed=0)
    p = rlsp.Problem.from_gymnasium(env, cell, horizon=3, theta_spec=[0.0, 1.0], theta_true=[0.0, 1.0])
    rollout_return(env, p, rightwards(p), episodes=4, living_reward=0.0)
    # every step went through the wrapper (and was put back afterwards);
    # each rollout started from its state as found
    assert env.counts == {"steps": 0}
    seen = []

    class Spy(Log):
        def step(self, action):
            seen.append(self.counts["steps"])
            return super().step(action)

    spy = Spy(lake())
    spy.reset(seed=0)
    rollout_return(spy, p, rightwards(p), episodes=2, living_reward=0.0)
    assert seen == [0, 1, 2, 0, 1, 2]


def test_a_rollout_through_wrappers_of_an_environment_never_reset_is_one_error():
    p = rlsp.Problem.from_gymnasium(lake(), cell, horizon=2, theta_spec=[0.0, 1.0], theta_true=[0.0, 1.0])
    fresh = gym.make("FrozenLake-v1", is_slippery=False)
    fresh.unwrapped.s = 0  # a state, but the wrappers were never reset
    with pytest.raises(rlsp.InvalidInputError, match=r"could not step the environment through its wrappers .*reset it"):
        rollout_return(fresh, p, rightwards(p, 2), episodes=1)
