"""Dense, scipy.sparse and deterministic-table inputs give the same MDP and
the same numbers; conversions back to numpy and scipy round-trip."""

import numpy as np
import pytest
import rlsp
import scipy.sparse as sp

from conftest import random_dense


def numbers(mdp, theta):
    problem = rlsp.Problem(mdp, observed_state=2, horizon=4, theta_spec=np.zeros(len(theta)))
    return problem.log_likelihood_gradient(theta)


def test_dense_and_every_sparse_format_agree(rng):
    p, features = random_dense(rng, 8, 3, 3)
    theta = rng.normal(size=3)
    dense = rlsp.TabularMdp(p, features)
    flat = p.reshape(8 * 3, 8)
    expected = numbers(dense, theta)
    for convert in (sp.csr_matrix, sp.csc_matrix, sp.coo_matrix, sp.lil_matrix, sp.csr_array, sp.coo_array):
        mdp = rlsp.TabularMdp(convert(flat), sp.csr_matrix(features))
        got = numbers(mdp, theta)
        assert got[0] == expected[0], convert
        np.testing.assert_array_equal(got[1], expected[1])
    np.testing.assert_array_equal(dense.transitions.toarray(), flat)
    np.testing.assert_array_equal(dense.features, features)


def test_duplicate_sparse_entries_are_summed(rng):
    p, features = random_dense(rng, 5, 2, 2)
    flat = sp.coo_matrix(p.reshape(10, 5))
    # Split every entry in two halves stored separately.
    doubled = sp.coo_matrix(
        (np.concatenate([flat.data / 2, flat.data / 2]),
         (np.concatenate([flat.row, flat.row]), np.concatenate([flat.col, flat.col]))),
        shape=flat.shape,
    )
    theta = rng.normal(size=2)
    a = numbers(rlsp.TabularMdp(p, features), theta)
    b = numbers(rlsp.TabularMdp(doubled, features), theta)
    assert a[0] == pytest.approx(b[0], abs=1e-14)
    np.testing.assert_allclose(a[1], b[1], atol=1e-14)


def test_successor_table_equals_its_dense_form(rng):
    n_states, n_actions = 7, 3
    table = rng.integers(0, n_states, size=(n_states, n_actions))
    p = np.zeros((n_states, n_actions, n_states))
    p[np.arange(n_states)[:, None], np.arange(n_actions)[None, :], table] = 1.0
    features = rng.normal(size=(n_states, 2))
    a = rlsp.TabularMdp(table, features, noop=0)
    b = rlsp.TabularMdp(p, features, noop=0)
    c = rlsp.TabularMdp(sp.csr_matrix(p.reshape(-1, n_states)), features, noop=0)
    assert a.is_deterministic and b.is_deterministic and c.is_deterministic
    theta = rng.normal(size=2)
    for m in (b, c):
        got, want = numbers(m, theta), numbers(a, theta)
        assert got[0] == want[0]
        np.testing.assert_array_equal(got[1], want[1])


def test_feature_names_default_and_custom(rng):
    p, features = random_dense(rng, 4, 2, 3)
    assert rlsp.TabularMdp(p, features).feature_names == ["f0", "f1", "f2"]
    assert rlsp.TabularMdp(p, features, feature_names=["x", "y", "z"]).feature_names == ["x", "y", "z"]


def test_built_in_problems_expose_their_arrays():
    p = rlsp.Problem.by_name("room/default")
    assert p.kind == "room"
    assert p.transitions.shape == (29 * 5, 29)
    assert p.features.shape == (29, 4)
    assert p.feature_names == p.mdp.feature_names
    np.testing.assert_array_equal(p.transitions.sum(axis=1), np.ones((145, 1)))
    assert p.initial_state is not None and p.start[p.initial_state] == 1.0
    assert "V" in p.render(p.initial_state)
    assert p.action_names == ["north", "south", "east", "west", "stay"]


def test_value_iteration_returns_values_and_policies(rng):
    p, features = random_dense(rng, 6, 3, 2)
    mdp = rlsp.TabularMdp(p, features)
    r = features @ np.array([1.0, -0.5])
    values, policy = mdp.soft_value_iteration(r, 4, temperature=0.5)
    assert values.shape == (5, 6) and policy.shape == (4, 6, 3)
    np.testing.assert_allclose(policy.sum(axis=2), 1.0, atol=1e-12)
    # V_t(s) = tau log sum_a exp(Q_t(s, a) / tau), Q from V_{t+1}.
    q = r[None, :, None] + np.einsum("sap,tp->tsa", p, values[1:])
    soft = 0.5 * np.log(np.exp(q / 0.5).sum(axis=2))
    np.testing.assert_allclose(values[:4], soft, rtol=1e-12)
    hard_values, hard_policy = mdp.hard_value_iteration(r, 4)
    np.testing.assert_allclose(hard_values[:4], (r[None, :, None] + np.einsum("sap,tp->tsa", p, hard_values[1:])).max(axis=2))
    assert set(np.unique(hard_policy)) <= {0.0, 1.0}


def test_float32_rows_are_renormalised_and_integer_dense_arrays_read():
    p32 = np.full((3, 2, 3), 1 / 3, dtype=np.float32)  # rows sum to 1 only within 1e-7
    mdp = rlsp.TabularMdp(p32, np.eye(3))
    np.testing.assert_allclose(mdp.transitions.sum(axis=1), 1.0, rtol=1e-15)
    sparse32 = rlsp.TabularMdp(sp.csr_matrix(p32.reshape(6, 3)), np.eye(3))
    assert (sparse32.transitions != mdp.transitions).nnz == 0
    dense_int = rlsp.TabularMdp(np.eye(2, dtype=int).reshape(2, 1, 2), np.eye(2))
    assert dense_int.is_deterministic


def test_pairs_that_share_a_successor_row_store_it_once(rng):
    # Every action of every state is one of three rows: the MDP keeps three,
    # and the transitions read back unchanged.
    n_states, n_actions = 6, 4
    rows = rng.dirichlet(np.ones(n_states), size=3)
    which = rng.integers(0, 3, size=(n_states, n_actions))
    which[:3, 0] = [0, 1, 2]
    p = rows[which]
    mdp = rlsp.TabularMdp(p, rng.normal(size=(n_states, 2)))
    assert not mdp.is_deterministic
    assert mdp.n_rows == 3
    assert mdp.n_transitions == n_states * n_actions * n_states
    np.testing.assert_array_equal(mdp.transitions.toarray(), p.reshape(-1, n_states))
    table = rlsp.TabularMdp(rng.integers(0, n_states, size=(n_states, n_actions)), np.zeros((n_states, 1)))
    assert (table.n_rows, table.n_transitions) == (n_states * n_actions, n_states * n_actions)
