"""The exceptions raised by rlsp.

Every error derives from :class:`RlspError`; errors about a wrong value
(shapes, ranges, lengths, names, malformed MDPs) also derive from
:class:`ValueError`. Messages are the one-line messages of the ``rlsp``
command line.
"""


class RlspError(Exception):
    """Base class of every error raised by rlsp. ``option`` names the
    keyword to change (``"prior_std"``), or is None when the error is not
    about one option."""

    option: "str | None" = None


class InvalidInputError(RlspError, ValueError):
    """A wrong value: a shape, a range, a length, a name, a malformed MDP."""


class ProblemFileError(InvalidInputError):
    """A problem file that cannot be read, parsed or built (file, line, column)."""


class InferenceError(RlspError):
    """A computation that cannot be done for these inputs, such as an observed
    state that Alice cannot reach in the horizon (p(s_0 | theta) = 0)."""


class MemoryBudgetError(RlspError, MemoryError):
    """Work whose estimated memory exceeds the budget (``rlsp.set_max_memory``,
    by default the machine's memory); refused before it
    allocates."""


__all__ = ["RlspError", "InvalidInputError", "ProblemFileError", "InferenceError", "MemoryBudgetError"]
