"""rlsp: Reward Learning by Simulating the Past, on any tabular MDP.

Given only the state s_0 a robot finds when it is deployed, infer the reward
theta that the person (Alice) who acted before it was optimising (Shah et
al., *Preferences Implicit in the State of the World*, ICLR 2019). The
numerics run in the Rust library ``rlsp``; every computation releases the
GIL, and ``TabularMdp`` and ``Problem`` pickle, so ``multiprocessing``, Dask
and Ray can ship them.

>>> import rlsp
>>> p = rlsp.Problem.by_name("room/default")
>>> round(p.evaluate(method="rlsp").score, 3)
1.0
"""

from rlsp._rlsp import (
    FAMILY_PATTERNS,
    JOINT_STEPS,
    PROBLEM_NAMES,
    AskResult,
    AskRound,
    ConflictReport,
    Evaluation,
    FeatureConflict,
    InferenceResult,
    JointInference,
    JointProblem,
    LaplaceApproximation,
    NutsSamples,
    PlanCheck,
    PosteriorSamples,
    Problem,
    TabularMdp,
    __version__,
    choices,
    defaults,
    max_memory,
    memory_budget,
    options,
    set_max_memory,
    table1,
)
from rlsp.errors import (
    InferenceError,
    InvalidInputError,
    MemoryBudgetError,
    ProblemFileError,
    RlspError,
)

__all__ = [
    "FAMILY_PATTERNS",
    "JOINT_STEPS",
    "PROBLEM_NAMES",
    "AskResult",
    "AskRound",
    "ConflictReport",
    "Evaluation",
    "FeatureConflict",
    "InferenceError",
    "InferenceResult",
    "InvalidInputError",
    "JointInference",
    "JointProblem",
    "LaplaceApproximation",
    "MemoryBudgetError",
    "NutsSamples",
    "PlanCheck",
    "PosteriorSamples",
    "Problem",
    "ProblemFileError",
    "RlspError",
    "TabularMdp",
    "__version__",
    "choices",
    "defaults",
    "max_memory",
    "memory_budget",
    "options",
    "set_max_memory",
    "table1",
]
