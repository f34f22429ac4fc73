"""Fuzzing the Python boundary: random shapes, dtypes (complex, object,
bool, ints, float16), NaN and infinities, negative and huge values and
wrong types thrown at every public constructor and method. Each call must
return or raise an exception of rlsp's hierarchy; Python's own
``TypeError`` / ``OverflowError`` are allowed only where the argument is not
even of the Python type the signature names (a str for an int), as for any
Python function. A ``PanicException`` (a ``BaseException``, so not caught
below) or a crash of the interpreter fails the run.

The examples are derandomised (the same cases on every run). How many ran
is printed at the end of the pytest run (``fuzz: N cases``).
``RLSP_FUZZ_EXAMPLES`` sets the examples per test: 400 by default (about
2,400 cases), 1700 in CI (over 10,000), 100 in ``./test.sh --quick``."""

import os

import numpy as np
import pytest
import rlsp

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

EXAMPLES = int(os.environ.get("RLSP_FUZZ_EXAMPLES", "400"))
FUZZ = settings(
    max_examples=EXAMPLES,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=list(HealthCheck),
)

# Every call's outcome, counted for the summary line (conftest.py).
CASES = {"n": 0}

ALLOWED = (rlsp.RlspError, TypeError, OverflowError)

NASTY_FLOATS = st.sampled_from(
    [0.0, -0.0, 1.0, -1.0, 0.5, 1e-320, 1e300, -1e300, float("nan"), float("inf"), float("-inf")]
)
NASTY_INTS = st.sampled_from([-(2**63), -1, 0, 1, 2, 3, 7, 100_001, 2**31, 2**63, 10**30])


def arrays():
    """Arrays of every dtype kind, 0 to 3 dimensions of up to 4."""
    dtypes = st.sampled_from(
        [np.float64, np.float16, np.int64, np.uint8, np.bool_, np.complex128]
    )
    shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)
    numeric = dtypes.flatmap(
        lambda d: hnp.arrays(d, shapes, elements=hnp.from_dtype(np.dtype(d), allow_nan=True)
                             if np.dtype(d).kind in "fc" else None)
    )
    objects = st.lists(st.one_of(NASTY_FLOATS, st.none(), st.text(max_size=2)), max_size=4).map(
        lambda v: np.array(v, dtype=object)
    )
    strings = st.lists(st.text(max_size=3), max_size=4).map(np.array)
    return st.one_of(numeric, objects, strings)


ANYTHING = st.one_of(
    arrays(),
    st.none(),
    st.booleans(),
    NASTY_INTS,
    NASTY_FLOATS,
    st.text(max_size=6),
    st.lists(NASTY_FLOATS, max_size=5),
    st.dictionaries(st.sampled_from(["f0", "f1", "vase", ""]), NASTY_FLOATS, max_size=3),
)


def call(f, *args, **kwargs):
    """Calls f; returns its result or None when it raised an allowed error."""
    CASES["n"] += 1
    try:
        return f(*args, **kwargs)
    except ALLOWED as e:
        assert str(e), f"{type(e).__name__} without a message"
        return None


def small_mdp(seed=0, n_states=4, n_actions=2, n_features=2):
    rng = np.random.default_rng(seed)
    p = rng.random((n_states, n_actions, n_states))
    p /= p.sum(axis=2, keepdims=True)
    return p, rng.uniform(-1, 1, (n_states, n_features))


def small_problem():
    p, f = small_mdp()
    mdp = rlsp.TabularMdp(p, f, noop=0)
    return rlsp.Problem(mdp, 1, 2, np.array([0.5, 0.0]), theta_true=np.array([1.0, -1.0]))


@FUZZ
@given(st.data())
def test_mdp_constructor(data):
    p, f = small_mdp()
    # Each argument valid, junk, or valid with one entry spoiled.
    def spoil(a):
        a = a.copy()
        idx = tuple(data.draw(st.integers(0, n - 1)) for n in a.shape)
        a[idx] = data.draw(NASTY_FLOATS)
        return a
    transitions = data.draw(st.one_of(st.just(p), st.builds(lambda: spoil(p)), ANYTHING))
    features = data.draw(st.one_of(st.just(f), st.builds(lambda: spoil(f)), ANYTHING))
    names = data.draw(st.one_of(st.none(), st.lists(st.sampled_from(["a", "b", "", "a"]), max_size=3), ANYTHING))
    noop = data.draw(st.one_of(st.none(), NASTY_INTS, ANYTHING))
    mdp = call(rlsp.TabularMdp, transitions, features, feature_names=names, noop=noop)
    if mdp is not None:
        call(mdp.reward, data.draw(ANYTHING))
        call(mdp.soft_value_iteration, data.draw(ANYTHING), data.draw(NASTY_INTS), data.draw(NASTY_FLOATS))
        call(mdp.hard_value_iteration, data.draw(ANYTHING), data.draw(NASTY_INTS))


@FUZZ
@given(st.data())
def test_problem_constructor(data):
    p, f = small_mdp()
    mdp = rlsp.TabularMdp(p, f, noop=0)
    arg = lambda valid: data.draw(st.one_of(st.just(valid), ANYTHING))  # noqa: E731
    problem = call(
        rlsp.Problem,
        data.draw(st.one_of(st.just(mdp), ANYTHING)),
        arg(1),
        arg(2),
        arg(np.array([0.5, 0.0])),
        theta_true=arg(np.array([1.0, -1.0])),
        initial_state=arg(None),
        temperature=arg(1.0),
        name=arg("fuzz"),
    )
    if problem is not None:
        call(problem.log_likelihood_gradient, arg(np.zeros(2)))
    call(rlsp.Problem.by_name, data.draw(ANYTHING))
    call(rlsp.Problem.from_toml, data.draw(st.one_of(st.text(max_size=40), ANYTHING)))


POSTERIOR = ("start", "horizon", "temperature")


def posterior_kwargs(data, keys):
    """Each keyword left out or set to junk."""
    out = {}
    for k in keys:
        if data.draw(st.booleans()):
            out[k] = data.draw(ANYTHING)
    return out


@FUZZ
@given(st.data())
def test_problem_methods(data):
    problem = PROBLEM
    theta = data.draw(st.one_of(st.just(np.array([0.1, -0.2])), ANYTHING))
    method = data.draw(st.sampled_from([
        "log_likelihood", "log_likelihood_gradient", "posterior_marginals", "start_posterior",
        "most_likely_past", "feature_counts", "horizon_evidence", "value_iteration", "render",
    ]))
    if method == "horizon_evidence":
        call(problem.horizon_evidence, theta, data.draw(st.one_of(st.integers(-2, 8), ANYTHING)),
             **posterior_kwargs(data, ("start", "temperature")))
    elif method == "value_iteration":
        call(problem.value_iteration, theta, **posterior_kwargs(data, ("horizon", "temperature")))
    elif method == "render":
        call(problem.render, data.draw(ANYTHING))
    elif method == "start_posterior":
        call(problem.start_posterior, theta, top=data.draw(st.one_of(st.integers(-1, 5), ANYTHING)),
             **posterior_kwargs(data, POSTERIOR))
    else:
        call(getattr(problem, method), theta, **posterior_kwargs(data, POSTERIOR))


EVALUATE_KEYS = (
    "weight", "inference", "robot_temperature", "robot_horizon", "living_reward", "rollout_seed",
    "start", "horizon", "temperature", "prior", "prior_std", "combine", "learning_rate",
    "tolerance", "init", "seed", "step_size", "baseline", "auxiliary", "auxiliary_count",
    "auxiliary_seed", "auxiliary_discount", "theta", "max_memory",
)


@FUZZ
@given(st.data())
def test_inference_and_evaluation(data):
    problem = PROBLEM
    # Counts that could make a valid call long (steps, samples, draws) stay
    # small or invalid; everything else is junk or left out.
    small = st.one_of(st.integers(-1, 3), st.sampled_from([2**63, 10**30]), st.text(max_size=2), st.none())
    which = data.draw(st.sampled_from(["infer", "sample", "nuts", "laplace", "evaluate", "conflicts",
                                       "memory", "table1"]))
    if which == "infer":
        kw = posterior_kwargs(data, POSTERIOR + ("prior", "prior_std", "combine", "learning_rate",
                                                 "tolerance", "init", "seed"))
        call(problem.infer, steps=data.draw(small), **kw)
    elif which == "sample":
        kw = posterior_kwargs(data, POSTERIOR + ("step_size", "seed", "prior", "prior_std"))
        call(problem.sample, samples=data.draw(small), burn_in=data.draw(small), **kw)
    elif which == "nuts":
        kw = posterior_kwargs(data, ("seed", "prior", "prior_std"))
        call(problem.nuts, draws=data.draw(small), tune=data.draw(small), chains=data.draw(small), **kw)
    elif which == "laplace":
        kw = posterior_kwargs(data, ("learning_rate", "tolerance", "init", "seed", "prior", "prior_std"))
        call(problem.laplace, steps=data.draw(small), **kw)
    elif which == "conflicts":
        kw = posterior_kwargs(data, ("method", "confidence", "seed", "prior", "prior_std"))
        if isinstance(kw.get("method"), str) and kw["method"] == "sampling":
            kw["method"] = "laplace"  # the random walk's 10,000 steps are slow for a fuzz case
        call(problem.conflicts, draws=data.draw(small), tune=data.draw(small), chains=data.draw(small), **kw)
    elif which == "evaluate":
        method = data.draw(st.one_of(st.sampled_from(["spec", "deviation", "reachability", "aup", "rlsp",
                                                      "theta", None]), ANYTHING))
        kw = posterior_kwargs(data, EVALUATE_KEYS)
        call(problem.evaluate, method=method, steps=data.draw(small), samples=data.draw(small),
             burn_in=data.draw(small), **kw)
    elif which == "memory":
        before = rlsp.max_memory()
        call(rlsp.set_max_memory, data.draw(ANYTHING))
        rlsp.set_max_memory(before)
        budget = call(rlsp.memory_budget, data.draw(ANYTHING))
        assert budget is None or budget.bytes >= 1
    else:
        methods = data.draw(st.one_of(st.lists(st.sampled_from(["spec", "rlsp", "x", ""]), max_size=3),
                                      ANYTHING))
        # A valid list with RLSP runs the whole inference for six problems
        # (half a second): those are left out; everything else is thrown.
        valid_with_rlsp = isinstance(methods, list) and "rlsp" in methods and set(methods) <= {"spec", "rlsp"}
        if not valid_with_rlsp:
            call(rlsp.table1, methods)


PROBLEM = small_problem()
