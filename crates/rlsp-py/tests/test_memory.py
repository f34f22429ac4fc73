"""Sparse features and the memory budget, seen from Python."""

import numpy as np
import pytest

import rlsp


@pytest.fixture
def budget():
    """Restores the default budget (the machine's memory) after a test."""
    yield
    rlsp.set_max_memory(None)


def test_one_hot_features_are_stored_sparse_and_read_dense():
    onehot = rlsp.Problem.by_name("room/grid-10-2-onehot").mdp
    plain = rlsp.Problem.by_name("room/grid-10-2").mdp
    assert onehot.feature_layout == "sparse"
    assert plain.feature_layout == "dense"
    f = onehot.features
    assert f.shape == (onehot.n_states, onehot.n_features)
    # The one-hot columns follow the room's own features: one cell per state.
    np.testing.assert_array_equal(f[:, 4:].sum(axis=1), np.ones(onehot.n_states))
    np.testing.assert_array_equal(f[:, :4], plain.features)


def test_sparse_and_dense_features_give_the_same_gradient():
    p = rlsp.Problem.by_name("room/grid-10-2-onehot")
    dense = rlsp.TabularMdp(
        p.mdp.transitions,
        p.mdp.features,
        feature_names=p.mdp.feature_names,
        noop=p.mdp.noop,
    )
    assert dense.feature_layout == "sparse"  # the same automatic choice
    theta = np.linspace(-1.0, 1.0, p.mdp.n_features)
    np.testing.assert_array_equal(dense.reward(theta), p.mdp.reward(theta))


def test_a_budget_too_small_refuses_with_one_line(budget):
    rlsp.set_max_memory("1M")
    assert rlsp.max_memory() == 1 << 20
    with pytest.raises(rlsp.MemoryBudgetError) as e:
        rlsp.Problem.by_name("room/grid-64-8")
    assert isinstance(e.value, MemoryError)
    message = str(e.value)
    assert "\n" not in message
    assert "1.00 MB" in message and "the memory budget" in message


def test_a_scoped_budget_holds_on_the_worker_threads():
    # Table 1 runs its cells on the thread pool: the budget of the block
    # must hold there, not only on the calling thread.
    with rlsp.memory_budget("1M"):
        with pytest.raises(rlsp.MemoryBudgetError):
            rlsp.table1()
    # And it ends with the block.
    assert len(rlsp.table1(methods=["spec"])) == 6


def test_dense_features_are_refused_over_the_budget(budget):
    mdp = rlsp.Problem.by_name("room/grid-32-6-onehot").mdp
    rlsp.set_max_memory(mdp.n_states * 8 * 100)
    with pytest.raises(rlsp.MemoryBudgetError, match="dense 65344 x 1028 feature matrix"):
        mdp.features


def test_bad_sizes_are_value_errors(budget):
    for bad in ["lots", "-1G", 1.5]:
        with pytest.raises(rlsp.InvalidInputError):
            rlsp.set_max_memory(bad)
    rlsp.set_max_memory(8 << 30)
    assert rlsp.max_memory() == 8 << 30
    rlsp.set_max_memory(None)
    assert rlsp.max_memory() is None


def test_dense_marginals_are_refused_over_the_budget(budget):
    # The past itself runs on the 741 states a past can occupy; only the
    # dense [H + 1, S] table of posterior_marginals needs the whole MDP
    # (21 x 1,047,552 numbers, 176 MB).
    p = rlsp.Problem.by_name("room/grid-64-8")
    states, _ = p.start_posterior("true")
    rlsp.set_max_memory("10M")
    assert p.start_posterior("true")[0].tolist() == states.tolist()
    with pytest.raises(rlsp.MemoryBudgetError, match="dense marginals"):
        p.posterior_marginals("true")


def test_grouping_a_users_stochastic_rows_is_checked_against_the_budget(budget):
    # 2,000 states x 2 actions, each row spread over 50 states: the matrix
    # itself is about 3 MB, grouping its rows needs more than 2 MB.
    rng = np.random.default_rng(0)
    n, a, k = 2000, 2, 50
    cols = rng.integers(0, n, size=(n * a, k))
    import scipy.sparse as sp

    p = sp.csr_matrix((np.full(n * a * k, 1.0 / k), (np.repeat(np.arange(n * a), k), cols.ravel())), shape=(n * a, n))
    features = np.zeros((n, 1))
    rlsp.set_max_memory("2M")
    with pytest.raises(rlsp.MemoryBudgetError, match="storing the transitions of an MDP of 2000 states"):
        rlsp.TabularMdp(p, features)
    rlsp.set_max_memory(None)
    assert not rlsp.TabularMdp(p, features).is_deterministic


def test_a_budget_for_one_block_or_one_evaluation_is_restored_after_it(budget):
    p = rlsp.Problem.by_name("room/grid-32-6")
    with rlsp.memory_budget("1M") as b:
        assert b.bytes == 1 << 20
        with pytest.raises(rlsp.MemoryBudgetError, match=r"1\.00 MB \(the memory budget\)"):
            p.evaluate(method="spec")
        with pytest.raises(rlsp.MemoryBudgetError):
            rlsp.Problem.by_name("room/grid-64-8")
    # The process's budget (none set) is back, and the block did not set it.
    assert rlsp.max_memory() is None
    assert p.evaluate(method="spec").score > 0
    with pytest.raises(rlsp.MemoryBudgetError, match=r"1\.00 MB"):
        p.evaluate(method="spec", max_memory="1M")
    assert p.evaluate(method="spec", max_memory=1 << 30).score == p.evaluate(method="spec").score
    with pytest.raises(rlsp.InvalidInputError):
        rlsp.memory_budget("lots")
