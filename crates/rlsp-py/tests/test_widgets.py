"""`rlsp.widgets.AskWidget`: the study's page in a notebook's frame. The
widget is built without a notebook (its messages to a frontend go nowhere);
the page is answered over HTTP, as the frame would answer it, and the
result must be the simulated session's with the same seed and answers.
Every wait is bounded in time. anywidget is in the pinned test
environment: the tests skip without it only outside CI."""

import json
import os
import shutil
import subprocess
import urllib.parse
import urllib.request

import pytest

import rlsp

try:
    import anywidget  # noqa: F401
except ImportError:
    REASON = "rlsp.widgets needs anywidget (pip install anywidget; pinned in requirements-test.txt)"
    if os.environ.get("CI"):
        pytest.fail(REASON + ", and CI must run it", pytrace=False)
    pytest.skip(REASON, allow_module_level=True)

from rlsp.widgets import AskWidget  # noqa: E402

PROBLEM = "room/far-vase"
TIMEOUT = 60


def answer(url, choice):
    """POSTs `choice` to the page's /api/answer; the next state."""
    parts = urllib.parse.urlsplit(url)
    req = urllib.request.Request(
        f"{parts.scheme}://{parts.netloc}/api/answer?{parts.query}",
        data=json.dumps({"choice": choice}).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    with urllib.request.urlopen(req, timeout=TIMEOUT) as r:
        return json.load(r)


def test_the_widget_asks_what_a_simulated_session_asks(tmp_path):
    p = rlsp.Problem.by_name(PROBLEM)
    simulated = p.ask(2, seed=3)
    log = tmp_path / "answers.jsonl"
    w = AskWidget(p, queries=2, seed=3, log=log, start_timeout=TIMEOUT)
    parts = urllib.parse.urlsplit(w.url)
    assert (parts.scheme, parts.hostname, parts.path) == ("http", "127.0.0.1", "/"), w.url
    assert parts.port and list(urllib.parse.parse_qs(parts.query)) == ["token"], w.url
    assert not w.done and w.result is None
    assert PROBLEM in w.frame_title
    with pytest.raises(TimeoutError):
        w.wait(timeout=0.1)
    for r in simulated.rounds:
        state = answer(w.url, r.answer)
    assert state["done"]
    got = w.wait(timeout=TIMEOUT)
    assert got is w.result
    assert [(r.question, r.answer) for r in got.rounds] == [(r.question, r.answer) for r in simulated.rounds]
    assert got.score == simulated.score
    assert got.initial_score == simulated.initial_score
    assert w.done
    assert w.status.startswith("Done: 2 question(s)")
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    assert lines[0]["problem"] == PROBLEM
    assert [x["choice"] for x in lines[1:]] == [r.answer for r in simulated.rounds]


def test_a_bad_keyword_raises_from_the_constructor():
    p = rlsp.Problem.by_name(PROBLEM)
    with pytest.raises(rlsp.InvalidInputError) as e:
        AskWidget(p, queries=1, port=70000, start_timeout=TIMEOUT)
    assert e.value.option == "port"
    refused = [({"answer": "browser"}, "answer"), ({"sessions": 2}, "sessions"), ({"on_ready": print}, "on_ready")]
    for kwargs, option in refused:
        with pytest.raises(rlsp.InvalidInputError) as e:
            AskWidget(p, queries=1, **kwargs)
        assert e.value.option == option


def test_the_frame_is_an_es_module_following_the_url(tmp_path):
    esm = AskWidget._esm
    assert "export default" in esm and "function render" in esm
    for needle in ('"change:"', "iframe", "frame.title", "frame.src = url", 'role", "status'):
        assert needle in esm, needle
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the module is not loaded")
    # It loads as a module and exports render (which needs a page to run).
    module = tmp_path / "widget.mjs"
    module.write_text(esm)
    check = ("const m = await import(process.argv[1]);"
             " if (typeof m.default.render !== 'function') process.exit(3);")
    out = subprocess.run([node, "--input-type=module", "-e", check, module.as_uri()],
                         capture_output=True, text=True, timeout=TIMEOUT)
    assert out.returncode == 0, out.stderr
