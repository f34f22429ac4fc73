"""Questions to Alice and the cautious robot: Problem.ask and evaluate(risk=)."""

import json
import subprocess

import pytest

import rlsp


def far_vase():
    return rlsp.Problem.by_name("room/far-vase")


def test_the_cautious_robot_walks_around_the_far_vase():
    p = far_vase()
    plain = p.evaluate("rlsp", inference="nuts", draws=500, tune=500)
    cautious = p.evaluate("rlsp", inference="nuts", draws=500, tune=500, risk="cvar:0.1")
    assert plain.score < 0.9
    assert cautious.score == pytest.approx(1.0, abs=1e-9)


def test_risk_needs_posterior_draws():
    with pytest.raises(rlsp.InvalidInputError, match="risk="):
        far_vase().evaluate("rlsp", risk="cvar:0.1")
    with pytest.raises(rlsp.InvalidInputError, match="risk="):
        far_vase().evaluate("rlsp", inference="nuts", risk="cvar:2")


def test_a_callback_answers_and_the_robot_follows():
    asked = []

    def alice(question):
        asked.append(question)
        if question["kind"] == "feature":
            return "bad" if question["feature"] == "broken_vases" else "indifferent"
        # Prefer whichever outcome breaks fewer vases (feature 0).
        return "A" if question["difference"][0] < 0 else "B"

    r = far_vase().ask(2, answer=alice, questions="features")
    assert len(r["rounds"]) == 2
    assert asked[0]["feature"] == "broken_vases"
    assert r["rounds"][0]["answer"] == "bad"
    assert r["initial_score"] < 0.9
    assert r["score"] == pytest.approx(1.0, abs=1e-9)
    assert set(r["rounds"][0]) >= {"question", "answer", "score", "posterior", "ess"}


def test_simulated_answers_match_the_command_line(rlsp_binary):
    r = far_vase().ask(2, seed=3)
    out = subprocess.run(
        [str(rlsp_binary), "ask", "room/far-vase", "--queries", "2", "--seed", "3", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    cli = json.loads(out.stdout)
    assert [x["answer"] for x in cli["rounds"]] == [x["answer"] for x in r["rounds"]]
    assert [x["question"] for x in cli["rounds"]] == [x["question"] for x in r["rounds"]]
    assert cli["score"] == pytest.approx(r["score"])


def test_a_reply_that_is_neither_choice_keeps_the_answers_given():
    replies = iter(["bad", "perhaps"])

    with pytest.raises(rlsp.InvalidInputError, match="good, bad or indifferent") as e:
        far_vase().ask(3, answer=lambda q: next(replies), questions="features")
    partial = e.value.partial
    assert len(partial["rounds"]) == 1
    assert partial["rounds"][0]["answer"] == "bad"


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"queries": 0}, "queries="),
        ({"acquisition": "best"}, "acquisition="),
        ({"questions": "any"}, "questions="),
        ({"inference": "gradient"}, "inference="),
        ({"candidates": 0}, "candidates="),
    ],
)
def test_bad_options_are_refused(kwargs, match):
    with pytest.raises(rlsp.InvalidInputError, match=match):
        far_vase().ask(**kwargs)


def test_choices_name_the_acquisitions():
    c = rlsp.choices()
    assert c["acquisition"] == ["evoi", "information", "volume", "random"]
    assert c["questions"] == ["comparisons", "features", "both"]
    assert rlsp.defaults()["risk"] == "mean"


def test_a_reply_index_is_taken_in_range_and_refused_out_of_it():
    r = far_vase().ask(1, answer=lambda q: q["replies"].index("bad") if q["kind"] == "feature" else 1,
                       questions="features")
    assert r["rounds"][0]["answer"] == "bad"
    with pytest.raises(rlsp.InvalidInputError, match="below 3") as e:
        far_vase().ask(1, answer=lambda q: 5, questions="features")
    assert e.value.partial["rounds"] == []


def test_the_result_is_typed_reads_by_name_and_pickles():
    import pickle

    r = far_vase().ask(2, seed=3)
    assert isinstance(r, rlsp.AskResult) and isinstance(r.rounds[0], rlsp.AskRound)
    assert r["rounds"][0]["answer"] == r.rounds[0].answer and r["score"] == r.score
    assert list(r) == ["rounds", "initial_score", "score", "feature_names"]
    assert set(r.rounds[0]) == set(r.rounds[0].keys()) and "posterior" in r.rounds[0].keys()
    with pytest.raises(KeyError):
        r["nope"]
    back = pickle.loads(pickle.dumps(r))
    assert [x.question for x in back.rounds] == [x.question for x in r.rounds]
    assert [x.posterior for x in back.rounds] == [x.posterior for x in r.rounds]
    assert (back.initial_score, back.score, back.feature_names) == (r.initial_score, r.score, r.feature_names)
    assert repr(back).startswith("AskResult(2 rounds, initial_score=")


def test_a_callback_that_raises_ends_the_session_with_the_rounds_so_far():
    replies = iter(["bad"])

    def alice(question):
        # The second question divides by zero.
        return next(replies, None) or 1 / 0

    with pytest.raises(rlsp.RlspError, match="answer= raised ZeroDivisionError at question 2") as e:
        far_vase().ask(3, answer=alice, questions="features")
    assert type(e.value) is rlsp.RlspError
    assert isinstance(e.value.__cause__, ZeroDivisionError)
    partial = e.value.partial
    assert [r["answer"] for r in partial["rounds"]] == ["bad"]
    # An interrupt is not a slip of the callback: it escapes as it is.
    def interrupted(question):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        far_vase().ask(1, answer=interrupted, questions="features")
