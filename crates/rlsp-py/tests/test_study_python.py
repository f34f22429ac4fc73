"""`Problem.ask(answer="browser")`: the study's page served from Python,
and `answer_log=` on the posterior methods (a study's answers as
likelihood terms)."""

import json
import subprocess
import sys
import urllib.request

import pytest

import rlsp

SCRIPT = r"""
import json, rlsp
p = rlsp.Problem.by_name("room/far-vase")
r = p.ask(2, answer="browser", seed=3, log=LOG)
print(json.dumps({"rounds": [[x.question, x.answer] for x in r.rounds], "score": r.score}), flush=True)
"""


def post(url, choice):
    base, token = url.split("/?token=")
    req = urllib.request.Request(
        f"{base}/api/answer?token={token}",
        data=json.dumps({"choice": choice}).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.load(r)


def test_the_browser_study_from_python_asks_what_a_simulated_one_asks(tmp_path):
    p = rlsp.Problem.by_name("room/far-vase")
    simulated = p.ask(2, seed=3)
    log = tmp_path / "answers.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-c", SCRIPT.replace("LOG", repr(str(log)))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = proc.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:") and "?token=" in url, url
        for r in simulated.rounds:
            post(url, r.answer)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    got = json.loads(out.strip().splitlines()[-1])
    assert got["rounds"] == [[r.question, r.answer] for r in simulated.rounds]
    assert got["score"] == simulated.score
    lines = log.read_text().splitlines()
    assert json.loads(lines[0])["problem"] == "room/far-vase"
    assert [json.loads(x)["choice"] for x in lines[1:]] == [r.answer for r in simulated.rounds]

    # The log's answers as likelihood terms move the posterior; with no
    # answer in it, nothing moves.
    before = p.nuts(draws=200, tune=200, chains=2)
    after = p.nuts(draws=200, tune=200, chains=2, answer_log=log)
    assert list(after.mean) != list(before.mean)
    empty = tmp_path / "empty.jsonl"
    empty.write_text(lines[0] + "\n")
    same = p.nuts(draws=200, tune=200, chains=2, answer_log=str(empty))
    assert list(same.mean) == list(before.mean)
    evaluated = p.evaluate(inference="nuts", draws=200, tune=200, chains=2, answer_log=log)
    assert evaluated.score is not None


def test_study_keywords_are_refused_where_they_do_nothing(tmp_path):
    p = rlsp.Problem.by_name("room/far-vase")
    with pytest.raises(rlsp.InvalidInputError, match="browser") as e:
        p.ask(1, port=8080)
    assert e.value.option == "port"
    with pytest.raises(rlsp.InvalidInputError, match="browser"):
        p.ask(1, answer="the browser")
    with pytest.raises(rlsp.InvalidInputError) as e:
        p.ask(1, answer="browser", port=70000)
    assert e.value.option == "port"
    with pytest.raises(rlsp.InvalidInputError) as e:
        p.ask(1, answer="browser", resume=True)
    assert e.value.option == "resume"
    for keyword, bad in [("host", 5), ("resume", 3), ("port", -1), ("port", 2**70), ("sessions", 2**70)]:
        with pytest.raises(rlsp.InvalidInputError) as e:
            p.ask(1, answer="browser", **{keyword: bad})
        assert e.value.option == keyword
    with pytest.raises(rlsp.InvalidInputError) as e:
        p.infer(answer_log=12)
    assert e.value.option == "answer_log"
    with pytest.raises(rlsp.InvalidInputError, match="cannot be read") as e:
        p.infer(answer_log=tmp_path / "none.jsonl")
    assert e.value.option == "answer_log"


INTERRUPTED = r"""
import signal, rlsp
# Python's own Ctrl-C handler, whatever this process inherited (a shell
# starts background jobs with SIGINT ignored).
signal.signal(signal.SIGINT, signal.default_int_handler)
p = rlsp.Problem.by_name("room/far-vase")
try:
    p.ask(2, answer="browser", seed=3, log=LOG)
except KeyboardInterrupt as e:
    print("interrupted:", e, flush=True)
"""


def test_ctrl_c_stops_a_browser_study_with_its_answers_logged(tmp_path):
    # SIGINT while the page is served (after one answer): the call ends
    # with KeyboardInterrupt within a fraction of a second, the answer given
    # kept in the log.
    import signal
    import time

    log = tmp_path / "answers.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-c", INTERRUPTED.replace("LOG", repr(str(log)))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = proc.stdout.readline().strip()
        assert "?token=" in url, url
        post(url, "A")
        began = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert "interrupted: the study was interrupted; the answers given are in its log" in out, (out, err)
    assert time.monotonic() - began < 10
    lines = log.read_text().splitlines()
    assert [json.loads(x)["choice"] for x in lines[1:]] == ["A"]
