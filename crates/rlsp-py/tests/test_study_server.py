"""The study server of `rlsp ask --answers browser` over HTTP, driving the
real binary as a subprocess (docs: /work/notes/study-contract.md, the
guide's "running a study").

Standard library only: http.client for requests, threads for concurrent
sessions, subprocess for the server. Everything is on 127.0.0.1, every
request and every wait is bounded in time, and every server started is
killed at the test's teardown, so nothing lingers.

What is checked: the 403s (no token, a wrong one, another site's Origin)
and that a refused request changes nothing; 404, 405, 413; the 400s (a bad
choice, a malformed body, an answer to a finished session) carrying the
unchanged state; the answer log, line by line as each answer returns;
SIGKILL and `--resume` (nothing lost, nothing asked twice, the same result
as an uninterrupted run); the settings refused at start (exit 2, one
`error:` line); 20 sessions answering at once with nothing lost or mixed,
concurrent answers to one session taken one at a time, requests queued as
the study ends still answered, one session's slow update not holding up
another's; and `--answer-log` on `rlsp infer` and `rlsp evaluate`.
"""

import http.client
import json
import os
import queue
import secrets
import signal
import socket
import subprocess
import threading
import time
import urllib.parse

import pytest

PROBLEM = "room/far-vase"
HOST = "127.0.0.1"
# Seconds any single request, start or exit may take before the test fails.
TIMEOUT = 30
TOKEN_CHARS = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_")
BODY_LIMIT = 4096
# What "A" and "B" stand for when the question asked is a feature question.
FEATURE_REPLY = {"A": "good", "B": "bad"}


# ---------------------------------------------------------------- helpers


class Session:
    """One session of a running study: its port and token."""

    def __init__(self, url):
        parts = urllib.parse.urlsplit(url)
        assert parts.scheme == "http", url
        assert parts.hostname == HOST, url
        assert parts.path == "/", url
        query = urllib.parse.parse_qs(parts.query)
        assert list(query) == ["token"], url
        self.url = url
        self.port = parts.port
        self.token = query["token"][0]
        self.origin = f"http://{HOST}:{self.port}"

    def request(self, method, path, body=None, headers=None, token=True):
        """(status, headers, raw body) of one request on a fresh
        connection; `token` True adds this session's token to the path,
        False none, a string that string."""
        if token is True:
            token = self.token
        if token:
            path += ("&" if "?" in path else "?") + "token=" + token
        return request(self.port, method, path, body, headers)

    def json(self, method, path, body=None, headers=None, token=True):
        status, head, data = self.request(method, path, body, headers, token)
        assert head.get("content-type", "").startswith("application/json"), (status, head, data)
        return status, json.loads(data)

    def state(self):
        status, value = self.json("GET", "/api/state")
        assert status == 200, value
        return value

    def post(self, body, headers=None, token=True, origin=True):
        """POSTs `body` (a dict as JSON, or bytes as they are) to
        /api/answer; `origin` True sends the page's own Origin."""
        if isinstance(body, dict):
            body = json.dumps(body).encode()
        head = {"Content-Type": "application/json"}
        if origin is True:
            head["Origin"] = self.origin
        elif origin:
            head["Origin"] = origin
        head.update(headers or {})
        return self.json("POST", "/api/answer", body, head, token)

    def answer(self, choice):
        """Answers `choice`, which must be taken: the next state. "A" and
        "B" to a feature question mean "good" and "bad"."""
        if choice in FEATURE_REPLY:
            question = self.state()["question"]
            if question is not None and question["kind"] == "feature":
                choice = FEATURE_REPLY[choice]
        status, value = self.post({"choice": choice})
        assert status == 200, value
        return value


def request(port, method, path, body=None, headers=None, timeout=TIMEOUT):
    conn = http.client.HTTPConnection(HOST, port, timeout=timeout)
    try:
        conn.request(method, path, body=body, headers=headers or {})
        response = conn.getresponse()
        data = response.read()
        return response.status, {k.lower(): v for k, v in response.getheaders()}, data
    finally:
        conn.close()


def _pump(stream, sink, lines):
    for line in stream:
        sink.append(line)
        if lines is not None:
            lines.put(line)
    if lines is not None:
        lines.put(None)


class Study:
    """`rlsp ask PROBLEM --answers browser --json` running, its URLs read."""

    def __init__(self, binary, *, problem=PROBLEM, sessions=1, queries=2, seed=0, log=None,
                 resume=False, extra=(), urls=True):
        self.cmd = [str(binary), "ask", problem, "--answers", "browser", "--host", HOST,
                    "--port", "0", "--sessions", str(sessions), "--queries", str(queries),
                    "--seed", str(seed), "--json", *extra]
        if log is not None:
            self.cmd += ["--log", str(log)]
        if resume:
            self.cmd.append("--resume")
        self.proc = subprocess.Popen(self.cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.out, self.err = [], []
        self._lines = queue.Queue()
        self._readers = [
            threading.Thread(target=_pump, args=(self.proc.stdout, self.out, self._lines), daemon=True),
            threading.Thread(target=_pump, args=(self.proc.stderr, self.err, None), daemon=True),
        ]
        for t in self._readers:
            t.start()
        self.sessions = []
        if urls:
            for _ in range(sessions):
                try:
                    line = self._lines.get(timeout=TIMEOUT)
                except queue.Empty:
                    pytest.fail(f"no URL within {TIMEOUT} s from {self.cmd}: stderr {''.join(self.err)}")
                if line is None:
                    self.proc.wait(timeout=TIMEOUT)
                    pytest.fail(f"{self.cmd} ended (exit {self.proc.returncode}) before printing "
                                f"its URLs: stderr {''.join(self.err)}")
                self.sessions.append(Session(line.strip()))

    @property
    def session(self):
        return self.sessions[0]

    def finish(self, timeout=TIMEOUT):
        """Waits for the exit (which must be 0): the JSON printed after the
        URLs."""
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{self.cmd} still running {timeout} s after its last answer")
        for t in self._readers:
            t.join(timeout=TIMEOUT)
        assert code == 0, "".join(self.err)
        return json.loads("".join(self.out[len(self.sessions):]))

    def kill(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=TIMEOUT)
        for t in self._readers:
            t.join(timeout=TIMEOUT)


@pytest.fixture
def study(rlsp_binary):
    """A factory of studies; each is killed at teardown if still running."""
    started = []

    def start(**kw):
        s = Study(rlsp_binary, **kw)
        started.append(s)
        return s

    yield start
    for s in started:
        s.kill()


def read_log(path):
    """The log's lines as JSON; each must be whole (end in a newline)."""
    text = path.read_text()
    assert text == "" or text.endswith("\n"), text[-200:]
    return [json.loads(line) for line in text.splitlines()]


def run(binary, *args, timeout=120):
    return subprocess.run([str(binary), *args], stdin=subprocess.DEVNULL, capture_output=True,
                          text=True, timeout=timeout)


def assert_unchanged(session, before, log=None, log_before=None):
    """The session's state (and log) are as they were."""
    after = session.state()
    assert after == before, "a refused request changed the session's state"
    if log is not None:
        assert read_log(log) == log_before, "a refused request changed the log"


def other_token(token):
    """A token of the same length and alphabet that differs only in its
    last character."""
    last = "A" if token[-1] != "A" else "B"
    return token[:-1] + last


# ------------------------------------------------------------ 1. refusals


def test_tokens_urls_and_page(study):
    """Each session's URL is http://127.0.0.1:PORT/?token=T with T 32
    URL-safe characters, distinct per session; the page is one HTML file
    served with no-store, no-referrer and a CSP."""
    s = study(sessions=3, queries=2)
    tokens = [x.token for x in s.sessions]
    assert len(set(tokens)) == 3
    assert len({x.port for x in s.sessions}) == 1
    for t in tokens:
        assert len(t) == 32 and set(t) <= TOKEN_CHARS, t
    status, head, body = s.session.request("GET", "/")
    assert status == 200
    assert head["content-type"].startswith("text/html")
    assert head["cache-control"] == "no-store"
    assert head["referrer-policy"] == "no-referrer"
    assert "default-src 'none'" in head["content-security-policy"]
    assert b"<html" in body.lower()
    # Each token opens its own session.
    for i, x in enumerate(s.sessions):
        st = x.state()
        assert st["session"] == i + 1 and st["round"] == 1 and st["answered"] == 0
        assert st["problem"] == PROBLEM and st["queries"] == 2 and st["done"] is False
    # The header carries a token as well as the query parameter does.
    status, st = s.session.json("GET", "/api/state", headers={"X-Rlsp-Token": s.session.token},
                                token=False)
    assert status == 200 and st["session"] == 1


def test_403_without_the_token_changes_nothing(study, tmp_path):
    log = tmp_path / "answers.jsonl"
    s = study(queries=2, log=log)
    x = s.session
    before = x.state()
    log_before = read_log(log)
    assert len(log_before) == 1  # the header
    wrong = [False, "", secrets.token_urlsafe(24), other_token(x.token), x.token[:-1],
             x.token + "A", x.token.lower() if x.token.lower() != x.token else x.token.upper()]
    for token in wrong:
        for method, path in [("GET", "/"), ("GET", "/api/state"), ("GET", "/nope"), ("PUT", "/api/answer")]:
            status, head, body = x.request(method, path, token=token)
            assert status == 403, (token, method, path, status)
            assert "error" in json.loads(body)
        status, value = x.post({"choice": "A"}, token=token)
        assert status == 403, (token, value)
        assert isinstance(value["error"], str) and value["error"]
        assert "state" not in value  # a refused request shows nothing of the session
        assert_unchanged(x, before, log, log_before)
    # A wrong token in the header is refused as in the query.
    status, _ = x.post({"choice": "A"}, headers={"X-Rlsp-Token": other_token(x.token)}, token=False)
    assert status == 403
    assert_unchanged(x, before, log, log_before)


def test_403_for_another_sites_origin_changes_nothing(study, tmp_path):
    log = tmp_path / "answers.jsonl"
    s = study(queries=2, log=log)
    x = s.session
    before = x.state()
    log_before = read_log(log)
    for origin in ["http://evil.example", f"http://evil.example:{x.port}", "null",
                   f"http://localhost:{x.port + 1}", f"http://{HOST}:{x.port + 1}",
                   f"https://{HOST}:{x.port}", f"http://{HOST}"]:
        status, value = x.post({"choice": "A"}, origin=origin)
        assert status == 403, (origin, value)
        assert isinstance(value["error"], str) and value["error"]
        assert_unchanged(x, before, log, log_before)
    # The page's own origin is accepted: the next question, one log line.
    after = x.answer("A")
    assert after["round"] == 2 and after["answered"] == 1
    assert after["rounds"][0]["question"] == before["question"]["text"]
    assert after["rounds"][0]["answer"] == "A"
    assert len(read_log(log)) == 2


def test_404_405_413(study, tmp_path):
    log = tmp_path / "answers.jsonl"
    s = study(queries=2, log=log)
    x = s.session
    before = x.state()
    log_before = read_log(log)
    for path in ["/nope", "/api", "/api/", "/api/state/", "/api/answers", "/index.html",
                 "/page.html", "/../Cargo.toml", "/%2e%2e/Cargo.toml", "/etc/passwd", "//api/state"]:
        status, head, body = x.request("GET", path)
        assert status == 404, (path, status, body[:200])
        assert "error" in json.loads(body)
    for method, path in [("PUT", "/api/answer"), ("GET", "/api/answer"), ("DELETE", "/api/answer"),
                         ("POST", "/api/state"), ("POST", "/"), ("PATCH", "/api/state")]:
        status, head, body = x.request(method, path, b'{"choice": "A"}',
                                       {"Content-Type": "application/json", "Origin": x.origin})
        assert status == 405, (method, path, status)
        assert "error" in json.loads(body)
        assert_unchanged(x, before, log, log_before)
    choice = json.dumps({"choice": "A"}).encode()
    for size in [BODY_LIMIT + 1, 5000, 1_000_000]:
        body = choice + b" " * (size - len(choice))  # valid JSON, only too long
        status, value = x.post(body)
        assert status == 413, (size, value)
        assert_unchanged(x, before, log, log_before)
    # At the limit it is read and taken.
    status, value = x.post(choice + b" " * (BODY_LIMIT - len(choice)))
    assert status == 200, value
    assert value["round"] == 2 and value["rounds"][0]["answer"] == "A"
    assert len(read_log(log)) == 2


# ------------------------------------------------------------------ 2. 400s

BAD_CHOICES = ["C", "", " ", "AB", "yes", "good", "cannot tell", "A\u0000", "\u00c5"]
MALFORMED = [b"", b"not json", b"{", b'{"choice": "A"', b"{}", b'{"answer": "A"}', b'{"Choice": "A"}',
             b'{"choice": 1}', b'{"choice": null}', b'{"choice": ["A"]}', b'{"choice": {"id": "A"}}',
             b'{"choice": true}', b'["A"]', b'"A"', b"A", b"choice=A", b"\xff\xfe{\x00", b"null"]


def assert_400(x, body, before, log, log_before):
    status, value = x.post(body)
    assert status == 400, (body, status, value)
    assert isinstance(value.get("error"), str) and value["error"], value
    assert "\n" not in value["error"], value["error"]
    assert value["state"] == before, f"the 400 for {body!r} carries another state"
    assert_unchanged(x, before, log, log_before)


def test_400_bad_choice_or_body_changes_nothing(study, tmp_path):
    """An unknown choice or a malformed body: 400 with the error and the
    state, which is unchanged (the same question, the same round), and no
    log line; the next good answer is taken as the first."""
    log = tmp_path / "answers.jsonl"
    s = study(queries=2, log=log)
    x = s.session
    before = x.state()
    log_before = read_log(log)
    for choice in BAD_CHOICES:
        assert_400(x, {"choice": choice}, before, log, log_before)
    for body in MALFORMED:
        assert_400(x, body, before, log, log_before)
    after = x.answer("B")
    assert after["round"] == 2 and after["answered"] == 1
    assert [r["answer"] for r in after["rounds"]] == ["B"]
    assert after["rounds"][0]["question"] == before["question"]["text"]
    lines = read_log(log)
    assert len(lines) == 2 and lines[1]["round"] == 1 and lines[1]["choice"] == "B"
    # The same checks on the second question.
    for body in [{"choice": "C"}, b"{}", b'{"choice": 2}']:
        assert_400(x, body, after, log, lines)
    x.answer("A")
    out = s.finish()
    assert [r["answer"] for r in out["rounds"]] == ["B", "A"]


def test_400_answer_to_a_finished_session(study, tmp_path):
    """With two sessions, session 1 finished while session 2 still runs:
    an answer to session 1 is a 400 with its (done) state, nothing logged,
    the server still up; session 2 unaffected, and the study's JSON has
    session 1 as it was finished."""
    log = tmp_path / "answers.jsonl"
    s = study(sessions=2, queries=2, log=log)
    one, two = s.sessions
    two_before = two.state()
    one.answer("A")
    done = one.answer("B")
    assert done["done"] is True and done["question"] is None
    assert done["round"] == 2 and done["answered"] == 2
    lines = read_log(log)
    assert [(l["session"], l["choice"]) for l in lines[1:]] == [(1, "A"), (1, "B")]
    for body in [{"choice": "A"}, {"choice": "B"}, {"choice": "cannot-tell"}, {"choice": "C"}, b"{}"]:
        assert_400(one, body, done, log, lines)
        assert s.proc.poll() is None, "the server ended with a session still running"
    assert two.state() == two_before
    two.answer("B")
    two.answer("B")
    out = s.finish()
    assert isinstance(out, list) and len(out) == 2
    assert [r["answer"] for r in out[0]["rounds"]] == ["A", "B"]
    assert [r["answer"] for r in out[1]["rounds"]] == ["B", "B"]
    assert [r["question"] for r in out[0]["rounds"]] == [r["question"] for r in done["rounds"]]


def test_409_an_answer_to_another_round_answers_nothing(study, tmp_path):
    """An answer naming its round (as the page sends it) is taken once: the
    same request again, or one naming a later round, is a 409 with the
    state, nothing logged."""
    log = tmp_path / "answers.jsonl"
    s = study(queries=2, log=log)
    (x,) = s.sessions
    first = x.state()
    status, after = x.post({"choice": "A", "round": 1})
    assert status == 200 and after["round"] == 2, after
    lines = read_log(log)
    for body in [{"choice": "A", "round": 1}, {"choice": "B", "round": 3}, {"choice": "B", "round": "2"}]:
        status, value = x.post(body)
        assert status == 409, (body, value)
        assert value["state"] == after and "question" in value["error"]
        assert read_log(log) == lines
    assert x.state() == after != first
    status, done = x.post({"choice": "B", "round": 2})
    assert status == 200 and done["done"] is True
    s.finish()


# ------------------------------------------------------------------ 3. log


def test_log_line_on_disk_when_the_answer_returns(study, tmp_path):
    """Header first; then, as soon as each POST returns, its line: the
    session, round, question (the text that was asked), kind, choice and
    time. A "cannot tell" is logged as such, and the next state asks
    another question in the same round, listing the skipped one."""
    log = tmp_path / "answers.jsonl"
    seed = 4
    s = study(queries=3, seed=seed, log=log)
    x = s.session
    header = read_log(log)
    assert len(header) == 1
    assert header[0] == {"rlsp_answer_log": 1, "problem": PROBLEM, "queries": 3, "seed": seed,
                         "features": ["broken_vases", "on_carpet", "at_goal(0,0)", "at_goal(4,0)"]}
    state = x.state()
    replies = ["cannot-tell", "A", "cannot-tell", "B", "A"]
    asked = []
    skipped = []
    for n, choice in enumerate(replies, start=1):
        question = state["question"]
        assert question is not None, state
        assert choice in [c["id"] for c in question["choices"]]
        start = time.time()
        nxt = x.answer(choice)
        end = time.time()
        lines = read_log(log)  # at once: the line is there when the reply is
        assert len(lines) == 1 + n
        line = lines[-1]
        assert set(line) >= {"session", "round", "question", "kind", "choice", "time"}
        assert line["session"] == 1
        assert line["round"] == state["round"]
        assert line["question"] == question["text"]
        assert line["kind"]["kind"] == question["kind"]
        assert line["choice"] == choice
        assert isinstance(line["time"], float)
        assert start - 1 <= line["time"] <= end + 1, (start, line["time"], end)
        if choice == "cannot-tell":
            skipped.append(question["text"])
            assert nxt["round"] == state["round"] and nxt["answered"] == state["answered"]
            assert nxt["question"]["text"] != question["text"]
            assert nxt["question"]["text"] not in skipped
            assert nxt["rounds"] == state["rounds"]
        else:
            asked.append((question["text"], line["kind"], choice))
            assert nxt["answered"] == state["answered"] + 1
            assert nxt["rounds"][-1]["question"] == question["text"]
        assert nxt["skipped"] == skipped
        state = nxt
    assert state["done"] is True
    out = s.finish()
    assert [(r["question"], r["kind"], r["answer"]) for r in out["rounds"]] == asked
    assert [l["round"] for l in read_log(log)[1:]] == [1, 1, 2, 2, 3]


# ------------------------------------------------------- 4. SIGKILL, resume


def comparable(out):
    """What an interrupted study must share with an uninterrupted one."""
    return {
        "rounds": [(r["question"], r["kind"], r["answer"], r["score"]) for r in out["rounds"]],
        "score": out["score"],
        "initial_score": out["initial_score"],
    }


def test_sigkill_then_resume_loses_nothing_and_asks_nothing_twice(study, tmp_path):
    seed, answers = 4, ["B", "A", "B"]
    # Run A: uninterrupted.
    a = study(queries=3, seed=seed)
    for choice in answers:
        a.session.answer(choice)
    want = a.finish()
    assert [r["answer"] for r in want["rounds"]] == answers
    asked = [r["question"] for r in want["rounds"]]
    assert len(set(asked)) == 3

    # Run B: one answer, then SIGKILL.
    log = tmp_path / "answers.jsonl"
    b = study(queries=3, seed=seed, log=log)
    assert b.session.state()["question"]["text"] == asked[0]
    at_kill = b.session.answer(answers[0])
    assert at_kill["question"]["text"] == asked[1]
    b.kill()
    assert b.proc.returncode == -signal.SIGKILL
    lines = read_log(log)
    assert len(lines) == 2
    assert lines[1]["question"] == asked[0] and lines[1]["choice"] == answers[0]

    # Resumed: round 2, the question run A asked second; nothing asked twice.
    c = study(queries=3, seed=seed, log=log, resume=True)
    assert c.session.token != b.session.token  # a new token: the old URL is dead
    state = c.session.state()
    assert state["round"] == 2 and state["answered"] == 1 and not state["done"]
    assert state["question"]["text"] == asked[1]
    assert [r["question"] for r in state["rounds"]] == asked[:1]
    assert state == {**at_kill, "session": 1}  # the very state the killed server showed
    assert read_log(log) == lines  # resuming appends nothing, rewrites nothing
    for choice in answers[1:]:
        c.session.answer(choice)
    got = c.finish()
    assert comparable(got) == comparable(want)
    assert got == want
    lines = read_log(log)
    assert [l["question"] for l in lines[1:]] == asked
    assert [l["choice"] for l in lines[1:]] == answers
    assert [l["round"] for l in lines[1:]] == [1, 2, 3]

    # Resumed once more, all done: the JSON at once, no URL, exit 0.
    start = time.time()
    d = run(c.cmd[0], *c.cmd[1:], timeout=TIMEOUT)
    assert d.returncode == 0, d.stderr
    assert time.time() - start < 10
    assert not d.stdout.startswith("http"), d.stdout[:200]
    assert json.loads(d.stdout) == want
    assert read_log(log) == lines


def test_sigkill_after_cannot_tell_resumes_the_skip(study, tmp_path):
    """A "cannot tell" is in the log too: resumed, the skipped question is
    still set aside and the same question is pending."""
    log = tmp_path / "answers.jsonl"
    b = study(queries=2, seed=2, log=log)
    b.session.answer("A")
    at_kill = b.session.answer("cannot-tell")
    assert len(at_kill["skipped"]) == 1 and at_kill["round"] == 2
    b.kill()
    assert [l["choice"] for l in read_log(log)[1:]] == ["A", "cannot-tell"]
    c = study(queries=2, seed=2, log=log, resume=True)
    state = c.session.state()
    assert state == at_kill
    c.session.answer("A")
    out = c.finish()
    assert len(out["rounds"]) == 2
    assert out["rounds"][1]["question"] == at_kill["question"]["text"]


def test_sigkill_with_sessions_resumes_each(study, tmp_path):
    """Two sessions killed at different points resume each at its own
    point, and a log of two sessions is refused with --sessions 1."""
    log = tmp_path / "answers.jsonl"
    b = study(sessions=2, queries=2, seed=1, log=log)
    one, two = b.sessions
    one.answer("A")
    one_at = one.answer("B")
    two_at = two.state()
    b.kill()
    c = study(sessions=2, queries=2, seed=1, log=log, resume=True)
    assert c.sessions[0].state() == one_at
    assert c.sessions[1].state() == two_at
    c.sessions[1].answer("B")
    c.sessions[1].answer("A")
    out = c.finish()
    assert [[r["answer"] for r in o["rounds"]] for o in out] == [["A", "B"], ["B", "A"]]
    assert [(l["session"], l["choice"]) for l in read_log(log)[1:]] == [(1, "A"), (1, "B"), (2, "B"), (2, "A")]


# ------------------------------------------------------ 5. refused at start


def assert_refused(result, *, stdout_empty=True):
    """Exit 2, exactly one stderr line, starting "error:", nothing on
    standard output."""
    lines = result.stderr.splitlines()
    assert result.returncode == 2, (result.returncode, result.stdout[:300], result.stderr)
    assert len(lines) == 1, f"stderr should be one `error:` line, is {lines!r}"
    assert lines[0].startswith("error:"), lines
    if stdout_empty:
        assert result.stdout == "", result.stdout[:300]


# A refusal comes before any inference: far within this many seconds.
REFUSAL_TIMEOUT = 15


def refuse(binary, *args):
    """Runs `rlsp ARGS`, which must be refused at start (see
    assert_refused); the result."""
    try:
        result = run(binary, *args, timeout=REFUSAL_TIMEOUT)
    except subprocess.TimeoutExpired as e:
        pytest.fail(f"`rlsp {' '.join(map(str, args))}` started (still running after "
                    f"{REFUSAL_TIMEOUT} s) instead of being refused; stdout {e.stdout!r}")
    assert_refused(result)
    return result


def answered_log(binary, path, *, problem=PROBLEM, seed=0, queries=2, replies=("A",), sessions=1):
    """A log of a real study (killed after `replies`)."""
    s = Study(binary, problem=problem, seed=seed, queries=queries, log=path, sessions=sessions)
    try:
        for x in s.sessions:
            for r in replies:
                x.answer(r)
    finally:
        s.kill()
    assert len(read_log(path)) == 1 + len(replies) * sessions
    return path


@pytest.fixture(scope="module")
def logs(rlsp_binary, tmp_path_factory):
    """Logs to resume from: one of room/default, one of room/far-vase with
    seed 0, one of two sessions."""
    d = tmp_path_factory.mktemp("logs")
    return {
        "room/default": answered_log(rlsp_binary, d / "default.jsonl", problem="room/default"),
        "seed0": answered_log(rlsp_binary, d / "seed0.jsonl", seed=0),
        "two": answered_log(rlsp_binary, d / "two.jsonl", sessions=2),
    }


def browser(*args, log=None, resume=False, problem=PROBLEM, seed=0, queries=2):
    cmd = ["ask", problem, "--answers", "browser", "--port", "0", "--queries", str(queries),
           "--seed", str(seed), "--json", *args]
    if log is not None:
        cmd += ["--log", str(log)]
    if resume:
        cmd.append("--resume")
    return cmd


def test_refused_log_exists_without_resume(rlsp_binary, tmp_path, logs):
    for text in ["x\n", "\n", json.dumps({"rlsp_answer_log": 1}) + "\n", logs["seed0"].read_text()]:
        log = tmp_path / "old.jsonl"
        log.write_text(text)
        r = refuse(rlsp_binary, *browser(log=log))
        assert "--log" in r.stderr and "resume" in r.stderr
        assert log.read_text() == text, "a refused start changed the log"


def test_refused_resume_without_log(rlsp_binary):
    r = refuse(rlsp_binary, *browser(resume=True))
    assert "--log" in r.stderr


def test_refused_resume_another_problems_log(rlsp_binary, logs):
    log = logs["room/default"]
    assert read_log(log)[0]["problem"] == "room/default"
    text = log.read_text()
    r = refuse(rlsp_binary, *browser(log=log, resume=True))
    assert "room/default" in r.stderr
    assert log.read_text() == text


def test_refused_resume_another_seeds_log(rlsp_binary, logs):
    log = logs["seed0"]
    text = log.read_text()
    r = refuse(rlsp_binary, *browser(log=log, resume=True, seed=1))
    assert "seed" in r.stderr
    assert log.read_text() == text


def test_refused_resume_with_other_queries_than_the_log(rlsp_binary, logs, tmp_path):
    """The header records `queries`; resumed with another --queries the
    study would go on under a header that contradicts its lines (3 answers
    under "queries": 2, a log that its own header's settings then cannot
    resume). Refused, as another seed is."""
    log = tmp_path / "q.jsonl"
    log.write_text(logs["seed0"].read_text())
    assert read_log(log)[0]["queries"] == 2
    r = refuse(rlsp_binary, *browser(log=log, resume=True, queries=3))
    assert "queries" in r.stderr


def test_refused_resume_fewer_sessions_than_the_log(rlsp_binary, logs):
    r = refuse(rlsp_binary, *browser("--sessions", "1", log=logs["two"], resume=True))
    assert "sessions" in r.stderr


def garbage_logs(good):
    """{name: text} of logs that cannot be resumed from."""
    header, *answers = good.read_text().splitlines(keepends=True)
    line = json.loads(answers[0])
    edited = lambda **kw: header + json.dumps({**line, **kw}) + "\n"  # noqa: E731
    return dict([
        ("empty", ""),
        ("blank lines", "\n\n"),
        ("not JSON", "garbage\n"),
        ("binary", "\x00\x01\x02"),
        ("a JSON list", "[1, 2]\n"),
        ("no rlsp_answer_log", json.dumps({"problem": PROBLEM}) + "\n"),
        ("another format", header.replace('"rlsp_answer_log":1', '"rlsp_answer_log":2')),
        ("header only, torn", header[: len(header) // 2]),
        ("a torn answer line", header + answers[0][: len(answers[0]) // 2]),
        ("an answer not JSON", header + "garbage\n"),
        ("an unknown choice", edited(choice="C")),
        ("another question's text", edited(question="Which do you prefer: A or B?")),
        ("another question's kind", edited(kind={"kind": "comparison", "difference": [1.0, 2.0, 3.0, 4.0]})),
        ("a feature not the header's", edited(kind={"kind": "feature", "feature": "apples"})),
        ("session 0", edited(session=0)),
        ("more answers than questions", header + answers[0] * 3),
    ])


GARBAGE = ["empty", "blank lines", "not JSON", "binary", "a JSON list", "no rlsp_answer_log", "another format",
           "header only, torn", "a torn answer line", "an answer not JSON", "an unknown choice",
           "another question's text", "another question's kind", "a feature not the header's", "session 0",
           "more answers than questions"]


@pytest.mark.parametrize("name", GARBAGE)
def test_refused_resume_garbage_log(rlsp_binary, logs, tmp_path, name):
    cases = garbage_logs(logs["seed0"])
    assert sorted(cases) == sorted(GARBAGE)
    text = cases[name]
    log = tmp_path / "bad.jsonl"
    log.write_text(text)
    r = refuse(rlsp_binary, *browser(log=log, resume=True))
    assert log.read_text() == text, f"{name}: a refused start changed the log"


def test_refused_resume_unreadable_log(rlsp_binary, tmp_path):
    for log in [tmp_path / "missing.jsonl", tmp_path]:  # a directory cannot be read as a log
        r = refuse(rlsp_binary, *browser(log=log, resume=True))
    bad = tmp_path / "latin1.jsonl"
    bad.write_bytes(b'{"rlsp_answer_log": 1, "problem": "\xe9"}\n')
    refuse(rlsp_binary, *browser(log=bad, resume=True))
    if os.geteuid() != 0:  # root reads any file
        locked = tmp_path / "locked.jsonl"
        locked.write_text("{}\n")
        locked.chmod(0)
        refuse(rlsp_binary, *browser(log=locked, resume=True))


@pytest.mark.parametrize("answers", ["simulated", "interactive"])
@pytest.mark.parametrize("flag", [["--host", HOST], ["--port", "0"], ["--log", "LOG"], ["--resume"],
                                  ["--sessions", "2"]])
def test_refused_study_flags_without_browser_answers(rlsp_binary, tmp_path, answers, flag):
    flag = [str(tmp_path / "x.jsonl") if f == "LOG" else f for f in flag]
    r = refuse(rlsp_binary, "ask", PROBLEM, "--answers", answers, "--queries", "2", *flag)
    assert flag[0] in r.stderr
    assert not (tmp_path / "x.jsonl").exists()


@pytest.mark.parametrize("args", [["--port", "70000"], ["--port", "-1"], ["--port", "x"], ["--sessions", "0"],
                                  ["--sessions", "1001"], ["--host", "not an address"]])
def test_refused_bad_study_settings(rlsp_binary, args):
    refuse(rlsp_binary, *browser(*args))


def test_refused_port_in_use(rlsp_binary):
    with socket.socket() as taken:
        taken.bind((HOST, 0))
        taken.listen()
        port = taken.getsockname()[1]
        r = refuse(rlsp_binary, *[a if a != "0" else str(port) for a in browser()])
        assert "--port" in r.stderr


def test_refused_answer_log_of_another_problem_on_infer_and_evaluate(rlsp_binary, logs, tmp_path):
    log = logs["room/default"]
    for cmd in [["infer", PROBLEM, "--json"], ["evaluate", PROBLEM, "--method", "rlsp", "--json"]]:
        r = refuse(rlsp_binary, *cmd, "--answer-log", str(log))
        assert "room/default" in r.stderr
        junk = tmp_path / "junk.jsonl"
        junk.write_text("garbage\n")
        refuse(rlsp_binary, *cmd, "--answer-log", str(junk))
        refuse(rlsp_binary, *cmd, "--answer-log", str(tmp_path / "missing"))


# ------------------------------------------------------------------ 6. load

LOAD_SESSIONS = 20
LOAD_QUERIES = 3


def pattern(i):
    """Session i's (from 0, in print order) replies: question k answered
    "A" if bit k of i is set, else "B"; every fourth session first says
    "cannot tell" to its second question."""
    replies = ["A" if i >> k & 1 else "B" for k in range(LOAD_QUERIES)]
    if i % 4 == 3:
        replies.insert(1, "cannot-tell")
    return replies


def test_load_20_sessions_at_once_nothing_lost_or_mixed(study, tmp_path, record_property):
    log = tmp_path / "answers.jsonl"
    start = time.monotonic()
    s = study(sessions=LOAD_SESSIONS, queries=LOAD_QUERIES, seed=7, log=log)
    assert len(s.sessions) == LOAD_SESSIONS
    assert len({x.token for x in s.sessions}) == LOAD_SESSIONS
    barrier = threading.Barrier(LOAD_SESSIONS, timeout=TIMEOUT)
    seen = [None] * LOAD_SESSIONS  # per session: (reply, state before, state after)
    failures = []

    def participant(i):
        x = s.sessions[i]
        try:
            steps = []
            barrier.wait()
            state = x.state()
            assert state["session"] == i + 1, state["session"]
            for reply in pattern(i):
                question = state["question"]
                assert question is not None, f"session {i + 1} done after {state['answered']}"
                choice = reply
                if question["kind"] == "feature" and reply in FEATURE_REPLY:
                    choice = FEATURE_REPLY[reply]
                status, nxt = x.post({"choice": choice})
                assert status == 200, nxt
                assert nxt["session"] == i + 1, (i + 1, nxt["session"])
                steps.append((choice, state, nxt))
                state = nxt
            assert state["done"] is True
            seen[i] = steps
        except BaseException as e:  # noqa: BLE001 -- reported below
            failures.append((i + 1, repr(e)))
            barrier.abort()

    threads = [threading.Thread(target=participant, args=(i,), daemon=True) for i in range(LOAD_SESSIONS)]
    answering = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=150)
    assert not any(t.is_alive() for t in threads), "a participant still waiting after 150 s"
    assert not failures, failures
    out = s.finish(timeout=60)
    elapsed = time.monotonic() - start
    record_property("load_seconds", round(elapsed, 2))
    record_property("load_answering_seconds", round(time.monotonic() - answering, 2))
    print(f"\n20 sessions x {LOAD_QUERIES} questions: {elapsed:.2f} s in all, "
          f"{time.monotonic() - answering:.2f} s answering")

    assert isinstance(out, list) and len(out) == LOAD_SESSIONS
    lines = read_log(log)
    assert lines[0]["rlsp_answer_log"] == 1
    assert len(lines) == 1 + sum(len(pattern(i)) for i in range(LOAD_SESSIONS))
    by_question = {}
    for i, (got, steps) in enumerate(zip(out, seen)):
        taken = [c for c, _, _ in steps if c != "cannot-tell"]
        assert [r["answer"] for r in got["rounds"]] == taken, f"session {i + 1}"
        asked = [before["question"]["text"] for c, before, _ in steps if c != "cannot-tell"]
        assert [r["question"] for r in got["rounds"]] == asked, f"session {i + 1}"
        mine = [l for l in lines[1:] if l["session"] == i + 1]
        assert [l["choice"] for l in mine] == [c for c, _, _ in steps], f"session {i + 1}'s log"
        assert [l["question"] for l in mine] == [b["question"]["text"] for _, b, _ in steps]
        assert [l["round"] for l in mine] == [b["round"] for _, b, _ in steps]
        assert steps[-1][2]["rounds"] == [{k: r[k] for k in ("question", "answer", "score")}
                                          for r in got["rounds"]]
        # Sessions are independent and start alike: the same replies give
        # the same session.
        by_question.setdefault(tuple(c for c, _, _ in steps), []).append(i)
        assert got == out[by_question[tuple(c for c, _, _ in steps)][0]], f"session {i + 1}"
    assert len(by_question) > 1
    assert elapsed < 120


def clicks(session, n, choice="B"):
    """`n` POSTs of `choice` to `session` at once: (status, JSON) of each,
    or (None, the exception) for one that got no response."""
    barrier = threading.Barrier(n, timeout=TIMEOUT)
    results = []

    def click():
        barrier.wait()
        try:
            results.append(session.post({"choice": choice}))
        except (OSError, http.client.HTTPException) as e:
            results.append((None, repr(e)))

    threads = [threading.Thread(target=click, daemon=True) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=TIMEOUT)
    assert len(results) == n
    return results


def test_concurrent_answers_to_one_session_are_taken_one_at_a_time(study, tmp_path):
    """Eight POSTs at once to one session of three questions (a person
    clicking fast, two tabs) while another session keeps the study open:
    exactly three are taken, one per question in turn, the other five are
    400s; the log holds exactly three lines, rounds 1, 2, 3, each question
    a different one."""
    log = tmp_path / "answers.jsonl"
    s = study(sessions=2, queries=3, seed=4, log=log)
    x = s.session
    results = clicks(x, 8)
    assert sorted(status for status, _ in results) == [200] * 3 + [400] * 5, results
    taken = sorted(v["answered"] for status, v in results if status == 200)
    assert taken == [1, 2, 3]
    for status, v in results:
        if status == 400:
            assert v["state"]["done"] is True and v["state"]["answered"] == 3
    lines = read_log(log)[1:]
    assert [(l["session"], l["round"], l["choice"]) for l in lines] == [(1, 1, "B"), (1, 2, "B"), (1, 3, "B")]
    assert len({l["question"] for l in lines}) == 3
    for _ in range(3):
        s.sessions[1].answer("A")
    out = s.finish()
    assert [r["question"] for r in out[0]["rounds"]] == [l["question"] for l in lines]


def test_requests_queued_when_the_study_ends_get_a_response(study):
    """The study's last answer, and while it is being taken (this one
    reruns NUTS, with many draws: over a second) seven more POSTs: the
    first ends the study; the seven, at the server before it ended, must
    each get their 400 (the study is done), not a connection closed without
    a response."""
    s = study(sessions=1, queries=2, seed=4, extra=["--draws", "20000", "--chains", "4"])
    s.session.answer("B")
    last = {}

    def answer():
        begun = time.monotonic()
        last["reply"] = s.session.post({"choice": "B"})
        last["took"] = time.monotonic() - begun

    t = threading.Thread(target=answer, daemon=True)
    t.start()
    time.sleep(0.05)
    begun = time.monotonic()
    results = clicks(s.session, 7)
    sent = time.monotonic() - begun
    t.join(timeout=TIMEOUT)
    s.finish()
    assert last["reply"][0] == 200, last
    dropped = [v for status, v in results if status is None]
    if last["took"] < 0.1:
        pytest.skip(f"the last answer was taken too fast ({last['took']:.3f} s) to tell")
    assert not dropped, (f"{len(dropped)} of 7 requests sent while the last answer was being taken "
                         f"({last['took']:.2f} s) got no response: {dropped[0]}")
    assert [status for status, _ in results] == [400] * 7, (results, sent)


def test_a_slow_update_does_not_hold_up_other_sessions(study):
    """While session 1's answer is being taken (its posterior updated, the
    next question chosen), session 2's page and state are served at once:
    each session waits on its own lock only (rlsp-serve's lib.rs says so).
    Many draws make an update take a few tenths of a second."""
    s = study(sessions=2, queries=3, seed=0, extra=["--draws", "50000", "--chains", "8"])
    one, two = s.sessions
    two.state()
    timings = []
    for _ in range(2):
        done = {}

        def post():
            begun = time.monotonic()
            one.answer("A")
            done["post"] = (begun, time.monotonic())

        t = threading.Thread(target=post, daemon=True)
        t.start()
        time.sleep(0.03)
        begun = time.monotonic()
        two.state()
        got = time.monotonic()
        t.join(timeout=TIMEOUT)
        post_begun, post_end = done["post"]
        timings.append((post_end - post_begun, got - begun))
    slow = [(p, g) for p, g in timings if p > 0.15]
    if not slow:
        pytest.skip(f"the updates were too quick to tell ({timings})")
    for p, g in slow:
        assert g < p / 2, (f"session 2's GET took {g:.3f} s while session 1's answer took "
                           f"{p:.3f} s: it waited for session 1's update")


# ------------------------------------------------------ 7. --answer-log


FEATURES = ["broken_vases", "on_carpet", "at_goal(0,0)", "at_goal(4,0)"]


def write_log(path, answers, seed=0):
    """A log of room/far-vase by hand: `answers` are (kind, choice)."""
    header = {"rlsp_answer_log": 1, "problem": PROBLEM, "features": FEATURES, "queries": len(answers),
              "seed": seed}
    lines = [header] + [{"session": 1, "round": k + 1, "question": f"question {k + 1}", "kind": kind,
                         "choice": choice, "time": 1.0e9 + k} for k, (kind, choice) in enumerate(answers)]
    path.write_text("".join(json.dumps(l) + "\n" for l in lines))
    return path


def infer(binary, *args):
    r = run(binary, "infer", PROBLEM, "--inference", "nuts", "--seed", "0", "--json", *args, timeout=TIMEOUT)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_answer_log_moves_the_posterior_on_infer(rlsp_binary, tmp_path, study):
    """Answers that all say the outcome breaking the vase is worse move the
    posterior mean (and median) of broken_vases down; the other features'
    means barely move. A log of a real study's answers is taken too."""
    plain = infer(rlsp_binary)
    assert plain["feature_names"] == FEATURES
    vase = FEATURES.index("broken_vases")
    # A breaks the vase for 17 more steps than B; B is preferred, five times;
    # and broken_vases is bad.
    worse = {"kind": "comparison", "difference": [17.0, 0.0, 0.0, 0.0]}
    log = write_log(tmp_path / "worse.jsonl", [(worse, "B")] * 5
                    + [({"kind": "feature", "feature": "broken_vases"}, "bad")])
    moved = infer(rlsp_binary, "--answer-log", str(log))
    assert moved["theta"][vase] < plain["theta"][vase] - 0.3, (plain["theta"], moved["theta"])
    assert moved["quantiles"]["0.5"][vase] < plain["quantiles"]["0.5"][vase] - 0.3
    assert moved["quantiles"]["0.95"][vase] < plain["quantiles"]["0.95"][vase]
    for f in range(len(FEATURES)):
        if f != vase:
            assert abs(moved["theta"][f] - plain["theta"][f]) < 0.15, (FEATURES[f], plain["theta"], moved["theta"])
    # The other way round moves it up: the choice is read, not just counted.
    better = write_log(tmp_path / "better.jsonl", [(worse, "A")] * 5)
    up = infer(rlsp_binary, "--answer-log", str(better))
    assert up["theta"][vase] > plain["theta"][vase] + 0.3
    # A real study's log: answered B (no vase broken) to its first question.
    real = tmp_path / "real.jsonl"
    s = study(queries=2, seed=0, log=real)
    first = s.session.state()["question"]
    assert first["pictures"][0]["counts"][0]["feature"] == "broken_vases"
    assert first["pictures"][0]["counts"][0]["value"] > first["pictures"][1]["counts"][0]["value"]
    s.session.answer("B")
    s.kill()
    from_study = infer(rlsp_binary, "--answer-log", str(real))
    assert from_study["theta"][vase] < plain["theta"][vase]


def test_answer_log_of_cannot_tell_only_changes_nothing(rlsp_binary, tmp_path):
    skips = write_log(tmp_path / "skips.jsonl",
                      [({"kind": "comparison", "difference": [17.0, 0.0, -19.0, 16.0]}, "cannot-tell"),
                       ({"kind": "feature", "feature": "broken_vases"}, "cannot-tell")])
    header_only = write_log(tmp_path / "header.jsonl", [])
    plain = infer(rlsp_binary)
    assert infer(rlsp_binary) == plain  # seeded: the comparison below means something
    assert infer(rlsp_binary, "--answer-log", str(skips)) == plain
    assert infer(rlsp_binary, "--answer-log", str(header_only)) == plain
    one = write_log(tmp_path / "one.jsonl", [({"kind": "feature", "feature": "broken_vases"}, "bad")])
    assert infer(rlsp_binary, "--answer-log", str(one)) != plain


def test_answer_log_on_evaluate(rlsp_binary, tmp_path):
    """evaluate --method rlsp takes the log as well: a log that moves the
    posterior changes the result; one of skips does not."""
    def evaluate(*args):
        r = run(rlsp_binary, "evaluate", PROBLEM, "--method", "rlsp", "--seed", "0", "--json", *args,
                timeout=TIMEOUT)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)

    worse = {"kind": "comparison", "difference": [17.0, 0.0, 0.0, 0.0]}
    plain = evaluate()
    skips = write_log(tmp_path / "skips.jsonl", [(worse, "cannot-tell")])
    assert evaluate("--answer-log", str(skips)) == plain
    moved = write_log(tmp_path / "worse.jsonl", [(worse, "A")] * 8)
    assert evaluate("--answer-log", str(moved)) != plain
