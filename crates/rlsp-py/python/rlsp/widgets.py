"""The study's questions inside a notebook: ``AskWidget`` serves the page of
``Problem.ask(answer="browser")`` from a background thread and shows it in
a frame in the cell's output, so a person answers the robot's questions
without leaving the notebook, and the notebook gets the ``AskResult``::

    import rlsp, rlsp.widgets
    p = rlsp.Problem.by_name("room/far-vase")
    w = rlsp.widgets.AskWidget(p, queries=3, seed=4, log="study.jsonl")
    w                      # the last line of a cell: the page, in a frame
    # ... once the questions are answered, in another cell:
    r = w.wait()           # the AskResult, as Problem.ask returns it

The page, its token, its log and its answers are those of ``rlsp ask
--answers browser`` (docs/guide/study.md); the widget adds only the frame,
a status line and a link to open the page in a tab. The frame loads the
page's URL (``http://127.0.0.1:PORT/?token=...``) in the browser that shows
the notebook, so that browser must reach the kernel's machine at that
address: a notebook run on one's own machine does; for a remote kernel,
fix the port (``port=``) and forward it. The study runs until its last
question is answered (or the kernel stops): Ctrl-C reaches only the
notebook's main thread, not the server's.

anywidget is optional: this module needs it (``pip install anywidget``), the
rest of the package does not.
"""

from __future__ import annotations

import threading
from typing import Any, Callable, List, Optional

try:
    import anywidget
    import traitlets
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("rlsp.widgets needs anywidget: pip install anywidget") from e

from rlsp.errors import InvalidInputError

__all__ = ["AskWidget"]

# The frame and the status line. anywidget loads this module in the
# notebook's page; ``render`` draws one view of the widget (a cell's output
# may show it more than once) and follows its synced traits.
_ESM = r"""
function render({ model, el }) {
  const status = document.createElement("p");
  status.setAttribute("role", "status");
  status.style.margin = "0 0 0.4em 0";
  const text = document.createElement("span");
  const link = document.createElement("a");
  link.target = "_blank";
  link.rel = "noopener noreferrer";
  link.textContent = "open in a new tab";
  status.append(text, " ", link);
  const frame = document.createElement("iframe");
  frame.style.width = "100%";
  frame.style.border = "1px solid #767676";
  frame.style.borderRadius = "4px";
  let shown = "";
  function update() {
    const url = model.get("url");
    const done = model.get("done");
    text.textContent = model.get("status");
    frame.title = model.get("frame_title");
    frame.style.height = model.get("height") + "px";
    // Once the study is over its server is gone: a frame already showing
    // the page keeps its last view; a view drawn later shows the status.
    if (url && url !== shown && !done) {
      shown = url;
      link.href = url;
      frame.src = url;
    }
    link.hidden = !shown || done;
    frame.hidden = !shown;
  }
  const traits = ["url", "status", "done", "frame_title", "height"];
  for (const t of traits) model.on("change:" + t, update);
  update();
  el.append(status, frame);
  return () => {
    for (const t of traits) model.off("change:" + t, update);
  };
}
export default { render };
"""


class AskWidget(anywidget.AnyWidget):
    """The robot's questions to one person, on the study's page in a frame.

    ``AskWidget(problem, queries, **ask_kwargs)`` starts
    ``problem.ask(queries, answer="browser", **ask_kwargs)`` in a daemon
    thread (the server releases the GIL, so the notebook stays usable) and
    waits up to ``start_timeout`` seconds for the page to be served, so that
    a bad keyword raises here, as ``Problem.ask`` would raise it (None waits
    as long as it takes; past the timeout it returns all the same, the
    frame appears once the page is served, and an error is ``wait()``'s).
    The keywords are ``ask``'s (``seed``, ``log``, ``resume``, ``host``,
    ``port``, ``acquisition``, the inference's...), but one person answers
    in a widget: ``answer``, ``on_ready`` and ``sessions`` other than 1 are
    refused (serve several people with ``Problem.ask(answer="browser",
    sessions=N)`` and hand out its URLs).

    Synced traits: ``url`` (the page's URL, token included; empty until it
    is served), ``status`` (the line above the frame), ``done`` (True once
    the study has ended, answered or failed), ``frame_title`` (the frame's
    accessible name) and ``height`` (the frame's, in pixels). ``result``
    and ``wait()`` give the ``AskResult``.

    Raises:
        InvalidInputError: a keyword ``ask`` refuses (``port=70000``), or
            one the widget refuses.
        RlspError: any other error of ``ask`` before the page is served.
    """

    _esm = _ESM
    url = traitlets.Unicode("").tag(sync=True)
    status = traitlets.Unicode("Starting the study...").tag(sync=True)
    done = traitlets.Bool(False).tag(sync=True)
    frame_title = traitlets.Unicode("The robot's questions").tag(sync=True)
    height = traitlets.Int(720).tag(sync=True)

    def __init__(
        self,
        problem: Any,
        queries: Optional[int] = None,
        *,
        start_timeout: Optional[float] = 60.0,
        **ask_kwargs: Any,
    ) -> None:
        for key in ("answer", "on_ready"):
            if key in ask_kwargs:
                _refuse(key, f"{key}= is the widget's own (it serves the page and shows it); leave it out")
        if ask_kwargs.get("sessions") not in (None, 1):
            _refuse(
                "sessions",
                "a widget shows one person's page; for several people use "
                'Problem.ask(answer="browser", sessions=N) and hand out its URLs',
            )
        super().__init__(frame_title=f"The robot's questions ({problem.name})")
        self._result: Any = None
        self._error: Optional[BaseException] = None
        # Set when the page is served or the study ends, whichever is first.
        self._started = threading.Event()
        self._thread = threading.Thread(
            target=self._run,
            args=(problem.ask, queries, ask_kwargs),
            name=f"rlsp study of {problem.name}",
            daemon=True,
        )
        self._thread.start()
        self._started.wait(start_timeout)
        if self._error is not None:
            self.close()
            raise self._error

    @property
    def result(self) -> Any:
        """The ``AskResult`` once the study is done, else None."""
        return self._result

    def wait(self, timeout: Optional[float] = None) -> Any:
        """Blocks until the last question is answered and returns the
        ``AskResult`` (what ``Problem.ask`` returns); re-raises the error
        that ended the study, if one did (an ``RlspError`` with its
        ``partial`` result). ``timeout`` in seconds (None: no limit); past
        it, ``TimeoutError``, and the study goes on."""
        self._thread.join(timeout)
        if self._thread.is_alive():
            page = self.url or "not served yet"
            raise TimeoutError(f"the study is not done after {timeout} s; its page is {page}")
        if self._error is not None:
            raise self._error
        return self._result

    def _run(self, ask: Callable[..., Any], queries: Optional[int], kwargs: Any) -> None:
        """The thread: serves the study until its end, then records the
        result or the error (never raises: a thread's exception would only
        be printed)."""
        try:
            result = ask(queries, answer="browser", on_ready=self._ready, **kwargs)
        except BaseException as e:  # re-raised by __init__ or wait()
            self._error = e
            self.status = f"The study stopped: {e}"
        else:
            self._result = result
            score = "" if result.score is None else f"; the robot's plan now scores {result.score:.3g}"
            self.status = f"Done: {len(result.rounds)} question(s) answered{score}."
        finally:
            # Whatever happened above, nobody waits for ever.
            self.done = True
            self._started.set()

    def _ready(self, urls: List[str]) -> None:
        """``on_ready``: the page is served (called on the study's thread)."""
        self.url = urls[0]
        self.status = "Answer the robot's questions in the frame below, or"
        self._started.set()


def _refuse(option: str, message: str) -> None:
    error = InvalidInputError(message)
    error.option = option
    raise error
