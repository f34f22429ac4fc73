"""The package's keywords against the library's one declaration of every
option (``rlsp.options()``, the same the command line builds its flags
from): each method takes the options its command declares and refuses an
out-of-range value naming the option (test_front_ends checks that the
docstrings state the declared defaults)."""

import inspect

import pytest

import rlsp

OPTIONS = {o["name"]: o for o in rlsp.options()}

# Each command of the library and the Python methods that offer it
# (the command line's `infer --inference` is four methods here).
METHODS = {
    "gradient": [rlsp.Problem.log_likelihood_gradient],
    "infer": [rlsp.Problem.infer, rlsp.Problem.sample, rlsp.Problem.nuts, rlsp.Problem.laplace],
    "evaluate": [rlsp.Problem.evaluate],
    "conflicts": [rlsp.Problem.conflicts],
    "ask": [rlsp.Problem.ask],
    "table1": [rlsp.table1],
}

# Where a keyword is spelled otherwise than the option it sets.
RENAMED = {"answer": "answers"}
# Older spellings kept as aliases, by command.
ALIASES = {("conflicts", "method"): "inference"}

# What a front end has that the other has not, and why. Python's own
# keywords: progress bars and an answer callback's reply.
# How Python hands things back rather than options of the computation: the
# progress bar, and the callable given a browser study's URLs (the command
# line prints them).
PYTHON_ONLY = {"progress", "on_ready"}
MISSING_IN_PYTHON = {
    # Python names the inference by the method (infer, sample, nuts,
    # laplace); the command line by --inference.
    ("infer", "inference"),
    # The memory budget is rlsp.memory_budget / set_max_memory around any
    # call; evaluate takes it as a keyword too.
    ("infer", "max_memory"),
    ("conflicts", "max_memory"),
    ("ask", "max_memory"),
    ("gradient", "max_memory"),
    ("table1", "max_memory"),
    # The task prior is several observations' (JointProblem.infer and
    # JointProblem.evaluate take it); a Problem is one observation.
    ("infer", "task_prior"),
    ("infer", "task_prior_std"),
    ("evaluate", "task_prior"),
    ("evaluate", "task_prior_std"),
    ("conflicts", "task_prior"),
    ("conflicts", "task_prior_std"),
    ("ask", "task_prior"),
    ("ask", "task_prior_std"),
}


def keywords(method):
    names = set(inspect.signature(method).parameters) - {"self"}
    return {RENAMED.get(n, n) for n in names}


def test_every_option_is_declared_once_with_its_default():
    assert len(OPTIONS) == len(rlsp.options())
    defaults = rlsp.defaults()
    for name, o in OPTIONS.items():
        assert o["kind"] in ("count", "number", "choice", "text", "switch")
        assert o["help"] and o["commands"], name
        assert defaults.get(name) == o["default"], name
        if o["kind"] == "choice":
            assert o["choices"], name


@pytest.mark.parametrize("command", sorted(METHODS))
def test_each_method_takes_the_options_its_command_declares(command):
    declared = {n for n, o in OPTIONS.items() if command in o["commands"]}
    taken = set().union(*(keywords(m) for m in METHODS[command]))
    missing = {o for o in declared - taken if (command, o) not in MISSING_IN_PYTHON}
    extra = taken - declared - PYTHON_ONLY
    extra -= {alias for c, alias in ALIASES if c == command}
    assert not missing, f"{command}: Python lacks {sorted(missing)}"
    assert not extra, f"{command}: undeclared keywords {sorted(extra)}"
    stale = {(c, o) for c, o in MISSING_IN_PYTHON if c == command and o in taken}
    assert not stale, f"listed as missing but present: {stale}"


def bad_values(o):
    """Values out of the declared range (or of the wrong type) for option
    ``o``, the ones just past each bound included: each must be refused
    naming it."""
    if o["kind"] == "count":
        bad = [2**70, "many", 1.5, int(o["high"]) + 1]
        bad.append(int(o["low"]) - 1)
        return bad
    if o["kind"] == "number":
        bad = [float("nan"), float("inf"), "wide"]
        if o["low"] is not None:
            open_low, open_high = o["open"]
            bad.append(o["low"] if open_low else o["low"] - 1e-9)
            if o["high"] is not None:
                bad.append(o["high"] + 1e-9 if not open_high else o["high"])
        return bad
    return []


def test_the_least_value_of_each_count_is_taken():
    # The declared minimum is the library's: a count at its least value
    # passes the keyword check (whatever the method then makes of it).
    problem = rlsp.Problem.by_name("room/default")
    for keyword, o in [("steps", OPTIONS["steps"]), ("candidates", OPTIONS["candidates"])]:
        fn = problem.infer if keyword == "steps" else problem.ask
        args = {keyword: int(o["low"])}
        if keyword == "candidates":
            args.update(queries=1, inference="laplace")
        fn(**args)


def calls(problem):
    """One call per command, taking keywords."""
    return {
        "infer": problem.infer,
        "sample": problem.sample,
        "nuts": problem.nuts,
        "laplace": problem.laplace,
        "evaluate": problem.evaluate,
        "conflicts": problem.conflicts,
        "ask": problem.ask,
    }


def test_every_out_of_range_keyword_is_refused_naming_its_option():
    problem = rlsp.Problem.by_name("room/default")
    refused = 0
    for name, fn in calls(problem).items():
        taken = set(inspect.signature(fn).parameters)
        for keyword in sorted(taken):
            o = OPTIONS.get(RENAMED.get(keyword, keyword))
            if o is None:
                continue
            for value in bad_values(o):
                with pytest.raises(rlsp.InvalidInputError) as err:
                    fn(**{keyword: value})
                assert err.value.option == keyword or err.value.option == o["name"], (name, keyword, value, err.value)
                refused += 1
    assert refused > 100
