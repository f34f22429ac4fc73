"""The study page (crates/rlsp-serve/src/page.html) in a real headless Chromium.

`rlsp ask --answers browser` serves the page; Playwright drives Debian's
chromium (never a downloaded browser) to answer the questions the way the
simulated person answers them with the same seed, by clicking one and by
pressing the other's key, and the server's JSON must then equal the
simulated run's: the same questions, answers and final score. axe-core,
injected into the page, checks the question view and the done view.

Needs /usr/bin/chromium, Playwright's Python package and axe-core
(tests/browser-deps.sh installs the last two). Where one is missing the test
is skipped, saying which; in CI (the CI environment variable set) it fails
instead, so the check cannot quietly stop running.
"""

import json
import os
import pathlib
import selectors
import subprocess
import time

import pytest

from conftest import ROOT

CHROMIUM = pathlib.Path(os.environ.get("RLSP_CHROMIUM", "/usr/bin/chromium"))
AXE = ROOT / "target" / "axe" / "package" / "axe.min.js"
SCREENSHOT = ROOT / "docs" / "results" / "browser-study.png"
# Debian's chromium in a container: no sandbox, no GPU, and none of the
# background traffic (without those flags it stalls here).
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
STUDY = ["ask", "room/far-vase", "--seed", "3", "--queries", "2", "--json"]


def missing(what):
    """Skip for a missing piece of the browser setup, or fail in CI."""
    reason = (f"the browser test needs {what}: `apt-get install chromium` and "
              "crates/rlsp-py/tests/browser-deps.sh install what it needs")
    if os.environ.get("CI"):
        pytest.fail(reason + ", and CI must run it")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def sync_playwright():
    if not CHROMIUM.is_file():
        missing(f"Debian's chromium at {CHROMIUM}")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("Playwright's Python package (crates/rlsp-py/requirements-browser.txt)")
    if not AXE.is_file():
        missing(f"axe-core at {AXE.relative_to(ROOT)}")
    return sync_playwright


def first_line(proc, timeout):
    """The first line the server prints (its URL), waiting at most `timeout` s."""
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + timeout
    line = b""
    while not line.endswith(b"\n"):
        left = deadline - time.monotonic()
        if left <= 0 or not sel.select(left):
            raise AssertionError(f"the server printed no URL within {timeout} s (got {line!r})")
        chunk = os.read(proc.stdout.fileno(), 1)
        if not chunk:
            raise AssertionError(f"the server ended before printing its URL (got {line!r})")
        line += chunk
    return line.decode().strip()


def axe_violations(page):
    """axe-core's violations on the page as it is now, as short readable lines."""
    page.add_script_tag(path=str(AXE))
    found = page.evaluate("""async () => {
        const r = await axe.run(document, { resultTypes: ["violations"] });
        return r.violations.map(v => v.id + " (" + v.impact + "): " + v.help + " at " +
                                     v.nodes.map(n => n.target.join(" ")).join(", "));
    }""")
    return found


def test_a_person_answers_in_chromium_as_the_simulated_person_would(sync_playwright, rlsp_binary, tmp_path):
    simulated = json.loads(subprocess.run([str(rlsp_binary), *STUDY, "--answers", "simulated"],
                                          check=True, capture_output=True, text=True, timeout=120).stdout)
    answers = [r["answer"] for r in simulated["rounds"]]
    assert len(answers) == 2, simulated["rounds"]

    stderr = open(tmp_path / "stderr.txt", "w+")
    server = subprocess.Popen([str(rlsp_binary), *STUDY, "--answers", "browser", "--port", "0"],
                              stdout=subprocess.PIPE, stderr=stderr)
    try:
        url = first_line(server, 60)
        assert url.startswith("http://127.0.0.1:") and "?token=" in url, url
        errors = []
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            try:
                page = browser.new_page(viewport={"width": 1200, "height": 900})
                page.on("pageerror", lambda e: errors.append(str(e)))
                page.goto(url)

                # Question 1: the question view, checked and (on request) photographed; answered by a click.
                page.get_by_role("heading", name="Question 1 of 2").wait_for(timeout=30_000)
                page.locator("#pictures svg[role=img]").first.wait_for()
                assert page.locator("#question-text").inner_text() == simulated["rounds"][0]["question"]
                assert axe_violations(page) == []
                if os.environ.get("RLSP_SCREENSHOT") == "1":
                    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
                    page.screenshot(path=str(SCREENSHOT), full_page=True)
                page.locator(f'button.choice[data-choice="{answers[0]}"]').click()

                # Question 2: answered by the key its button names (aria-keyshortcuts).
                page.get_by_role("heading", name="Question 2 of 2").wait_for(timeout=30_000)
                button = page.locator(f'button.choice[data-choice="{answers[1]}"]')
                button.wait_for()
                page.wait_for_function("() => !document.querySelector('button.choice').disabled")
                assert page.locator("#question-text").inner_text() == simulated["rounds"][1]["question"]
                page.keyboard.press(button.get_attribute("aria-keyshortcuts"))

                # Done: the final panel, checked too.
                page.get_by_role("heading", name="Done — thank you").wait_for(timeout=30_000)
                assert axe_violations(page) == []
            finally:
                browser.close()
        assert errors == [], errors
        out, _ = server.communicate(timeout=60)
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()
    stderr.seek(0)
    assert server.returncode == 0, stderr.read()

    served = json.loads(out)
    assert [(r["question"], r["answer"]) for r in served["rounds"]] == \
        [(r["question"], r["answer"]) for r in simulated["rounds"]]
    assert served["score"] == pytest.approx(simulated["score"], abs=1e-12)
    assert [r["score"] for r in served["rounds"]] == pytest.approx([r["score"] for r in simulated["rounds"]], abs=1e-12)
