"""Type stubs of the native module ``rlsp._rlsp`` (re-exported by ``rlsp``)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
#: None (the problem's own start), "known", "uniform", or a distribution [S].
Start = Union[None, Literal["known", "uniform"], ArrayLike]
Prior = Literal["gaussian", "laplace", "none"]
Combine = Literal["additive", "bayesian"]
Method = Literal["spec", "deviation", "reachability", "aup", "rlsp"]
#: RLSP's inference ("gradient" is an older spelling of "gradient-ascent").
Inference = Literal["gradient-ascent", "sampling", "nuts", "laplace", "gradient"]
Init = Literal["random", "zero"]
#: None (the problem's own), a number of actions, or "auto" (the largest evidence).
Horizon = Union[None, int, Literal["auto"]]
#: A reward: an array [F], a dict of feature name to weight (the others 0),
#: or the command line's text ("true", "spec", "broken_vases=-1", "-1,0,1,0").
Theta = Union[ArrayLike, Dict[str, float], str]

PROBLEM_NAMES: List[str]
FAMILY_PATTERNS: List[str]
__version__: str

def defaults() -> Dict[str, str]:
    """The library's default of every option, in words, by keyword name: what
    an argument left at None means."""

def choices() -> Dict[str, List[str]]:
    """Every named choice's values, by keyword name (the command line's too)."""

def set_max_memory(size: Union[None, int, str]) -> None:
    """Sets the memory budget (bytes, "100M", "8G"; None: the machine's memory)."""

def max_memory() -> Optional[int]:
    """The budget set by set_max_memory, or None."""

class memory_budget:
    """``with memory_budget("2G"):`` a budget for the computations started on
    this thread inside the block (it holds on every worker thread they use);
    the previous one is back after it."""
    def __init__(self, size: Union[int, str]) -> None: ...
    def __enter__(self) -> "memory_budget": ...
    def __exit__(self, *exc: Any) -> bool: ...
    @property
    def bytes(self) -> int: ...

def table1(methods: Optional[List[Method]] = None) -> List[Dict[str, Any]]:
    """Table 1 of the paper as the rows of ``rlsp table1 --json``: dicts with
    ``problem``, ``method`` and ``score``. ``methods``: any of "spec",
    "deviation", "reachability", "aup", "rlsp" (default: the paper's four);
    rows follow that order whatever the list's order."""

class TabularMdp:
    """A finite MDP with linear state features.

    ``transitions``: a dense float array [S, A, S]; a scipy.sparse matrix or
    array [S*A, S] (row s*A + a, duplicates summed); or an integer array
    [S, A] of successors. ``features``: dense or scipy.sparse [S, F].
    """

    def __init__(
        self,
        transitions: Any,
        features: Any,
        feature_names: Optional[List[str]] = None,
        noop: Optional[int] = None,
    ) -> None: ...
    @staticmethod
    def from_seals(env: Any, feature_names: Optional[List[str]] = None, noop: Optional[int] = None) -> "TabularMdp":
        """A seals tabular environment: its transition_matrix and its
        observation_matrix as the features."""
    @property
    def n_states(self) -> int: ...
    @property
    def n_actions(self) -> int: ...
    @property
    def n_features(self) -> int: ...
    @property
    def feature_layout(self) -> Literal["dense", "sparse"]: ...
    @property
    def noop(self) -> Optional[int]: ...
    @property
    def is_deterministic(self) -> bool: ...
    @property
    def n_transitions(self) -> int:
        """Non-zeros of P, counted per state and action."""
    @property
    def n_rows(self) -> int:
        """Successor rows stored: each distinct row of P once."""
    @property
    def feature_names(self) -> List[str]: ...
    @property
    def features(self) -> FloatArray:
        """[S, F], a copy."""
    @property
    def transitions(self) -> Any:
        """scipy.sparse.csr_matrix [S*A, S]."""
    def reward(self, theta: ArrayLike) -> FloatArray:
        """r = Phi theta, [S]."""
    def soft_value_iteration(
        self, reward: ArrayLike, horizon: int, temperature: float = 1.0
    ) -> Tuple[FloatArray, FloatArray]:
        """(values [H + 1, S], policy [H, S, A]) for a reward [S] or [H + 1, S]."""
    def hard_value_iteration(self, reward: ArrayLike, horizon: int) -> Tuple[FloatArray, FloatArray]:
        """As soft_value_iteration at temperature 0 (max over actions)."""

class InferenceResult:
    """Gradient ascent's result (Problem.infer)."""

    theta: FloatArray
    log_likelihood: float
    steps: int
    converged: bool
    termination: Literal["converged", "max_steps"]
    trace_log_posterior: FloatArray
    trace_gradient_norm: FloatArray
    #: why theta may not be the posterior mode (empty if none)
    warnings: List[str]

class PosteriorSamples:
    """A Metropolis-Hastings chain's kept samples (Problem.sample)."""

    samples: FloatArray
    log_posteriors: FloatArray
    mean: FloatArray
    std: FloatArray
    ess: FloatArray
    acceptance_rate: float
    #: why the posterior mean may not be reliable (low ESS, acceptance outside [0.1, 0.7])
    warnings: List[str]

class NutsSamples:
    """The No-U-Turn sampler's chains (Problem.nuts)."""

    #: kept draws, [chains, draws, F]
    draws: FloatArray
    mean: FloatArray
    std: FloatArray
    #: 5%, 50% and 95% quantiles, [F, 3]
    quantiles: FloatArray
    ess_bulk: FloatArray
    ess_tail: FloatArray
    rhat: FloatArray
    #: divergent transitions per chain
    divergences: List[int]
    #: tree depth of each kept draw, [chains, draws]
    tree_depths: FloatArray
    gradient_evaluations: int
    warnings: List[str]

class LaplaceApproximation:
    """The Laplace approximation at the posterior mode (Problem.laplace)."""

    mean: FloatArray
    std: FloatArray
    #: [F, F]
    covariance: FloatArray
    #: [F, F]
    correlations: FloatArray
    #: [F, F]
    hessian: FloatArray
    log_evidence: float

class FeatureConflict:
    """One feature's verdict: theta_Alice's marginal posterior against theta_spec."""
    @property
    def feature(self) -> str: ...
    @property
    def theta_spec(self) -> float: ...
    @property
    def mean(self) -> float: ...
    @property
    def std(self) -> float: ...
    @property
    def lower(self) -> float: ...
    @property
    def upper(self) -> float: ...
    @property
    def p_opposite(self) -> Optional[float]: ...
    @property
    def verdict(self) -> Literal["conflict", "agrees", "learned", "uncertain"]: ...
    def to_dict(self) -> Dict[str, Any]: ...

class PlanCheck:
    """What the posterior's uncertainty does to the robot's plan."""
    @property
    def samples(self) -> int: ...
    @property
    def stays_optimal(self) -> float: ...
    @property
    def expected_regret(self) -> float: ...
    @property
    def regret_by_feature(self) -> List[float]: ...
    @property
    def most_plan_changing(self) -> Optional[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...

class ConflictReport:
    """``Problem.conflicts``: a verdict per feature and the plan check;
    ``report["plan"]`` reads the dict of ``rlsp conflicts --json``."""
    @property
    def confidence(self) -> float: ...
    @property
    def features(self) -> List[FeatureConflict]: ...
    @property
    def plan(self) -> PlanCheck: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __getitem__(self, key: str) -> Any: ...

class Evaluation:
    """A method scored by the paper's protocol (Problem.evaluate)."""

    method: str
    score: float
    achieved: float
    best: float
    theta: FloatArray
    theta_alice: Optional[FloatArray]
    trajectory_states: IntArray
    trajectory_actions: IntArray
    policy: FloatArray

class Problem:
    """An RLSP problem: a world, Alice's start, horizon and temperature, the
    observed state, and the specified and true rewards. Without an
    initial_state Alice's start is uniform."""

    def __init__(
        self,
        mdp: TabularMdp,
        observed_state: int,
        horizon: int,
        theta_spec: ArrayLike,
        theta_true: Optional[ArrayLike] = None,
        initial_state: Union[None, int, Literal["uniform"], ArrayLike] = None,
        temperature: float = 1.0,
        name: str = "custom",
    ) -> None: ...
    @staticmethod
    def by_name(name: str) -> "Problem":
        """A built-in problem or generated family by name."""
    @staticmethod
    def from_file(path: Union[str, "PathLike[str]"]) -> "Problem":
        """A problem file (docs/problem-files.md); ProblemFileError on failure."""
    @staticmethod
    def from_toml(text: str, path: str = "<toml>") -> "Problem":
        """Problem-file text; path names it in errors and is the default name."""
    def to_toml(self) -> str:
        """A problem file that builds exactly this problem (``rlsp show --toml``);
        InvalidInputError for a problem the format cannot hold."""
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def mdp(self) -> TabularMdp: ...
    @property
    def observed_state(self) -> int: ...
    @property
    def initial_state(self) -> Optional[int]: ...
    @property
    def start(self) -> FloatArray:
        """Alice's start distribution [S]."""
    @property
    def horizon(self) -> int: ...
    @property
    def temperature(self) -> float: ...
    @property
    def theta_spec(self) -> FloatArray: ...
    @property
    def theta_true(self) -> Optional[FloatArray]: ...
    @property
    def feature_names(self) -> List[str]: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def transitions(self) -> Any: ...
    @property
    def features(self) -> FloatArray: ...
    def render(self, state: int) -> str:
        """The state drawn as text by its environment (built-in kinds);
        to_toml() has the problem-file maps that ``rlsp show`` draws."""
    def log_likelihood(
        self,
        theta: Theta,
        start: Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> float: ...
    def posterior_marginals(
        self,
        theta: Theta,
        start: Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> FloatArray:
        """p(s_t = s | s_0, theta), [H + 1, S]; rows sum to 1."""
    def start_posterior(
        self,
        theta: Theta,
        top: int = 5,
        start: Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> Tuple[IntArray, FloatArray]:
        """(states [k], probabilities [k]) of the top most probable starts
        p(s_{-H} | s_0, theta), most probable first."""
    def most_likely_past(
        self,
        theta: Theta,
        start: Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> Tuple[IntArray, IntArray, float]:
        """(states [H + 1], actions [H], joint log-probability) of the most
        probable past ending at s_0."""
    def feature_counts(
        self,
        theta: Theta,
        start: Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> Dict[str, FloatArray]:
        """{"past", "free", "correction"}: [F] each; (past - free +
        correction) / temperature is the gradient of log_likelihood."""
    def choose_horizon(
        self,
        max_horizon: Optional[int] = None,
        *,
        start: Start = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
    ) -> Tuple[int, FloatArray]:
        """(H with the largest Laplace evidence, ln evidence [max_horizon] for
        H = 1..max_horizon, NaN where s_0 is unreachable); max_horizon
        defaults to max(2 H, 20) as ``--horizon auto`` searches."""
    def horizon_evidence(
        self,
        theta: Theta,
        max_horizon: int,
        start: Start = None,
        temperature: Optional[float] = None,
    ) -> FloatArray:
        """log p(s_0 | theta, H) for H = 0..max_horizon from one pass,
        ``[max_horizon + 1]``, -inf where s_0 is unreachable in H steps."""
    def log_likelihood_gradient(
        self,
        theta: Theta,
        start: Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
        algorithm: Literal["adjoint", "dp"] = "adjoint",
    ) -> Tuple[float, FloatArray]: ...
    def infer(
        self,
        *,
        start: Start = None,
        horizon: Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[Combine] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[Init] = None,
        seed: Optional[int] = None,
        progress: bool = False,
    ) -> InferenceResult: ...
    def sample(
        self,
        samples: Optional[int] = None,
        *,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        seed: Optional[int] = None,
        start: Start = None,
        horizon: Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[Combine] = None,
        progress: bool = False,
    ) -> PosteriorSamples: ...
    def nuts(
        self,
        draws: Optional[int] = None,
        *,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
        seed: Optional[int] = None,
        start: Start = None,
        horizon: Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[Combine] = None,
        progress: bool = False,
    ) -> NutsSamples: ...
    def laplace(
        self,
        *,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[Init] = None,
        seed: Optional[int] = None,
        start: Start = None,
        horizon: Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[Combine] = None,
        progress: bool = False,
    ) -> LaplaceApproximation: ...
    def conflicts(
        self,
        method: Optional[Literal["nuts", "laplace", "sampling"]] = None,
        *,
        confidence: Optional[float] = None,
        draws: Optional[int] = None,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
        seed: Optional[int] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[Init] = None,
        samples: Optional[int] = None,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        start: Start = None,
        horizon: Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
        progress: bool = False,
    ) -> ConflictReport: ...
    def evaluate(
        self,
        method: Optional[Union[Method, Literal["theta"]]] = None,
        *,
        theta: Optional[Theta] = None,
        theta_alice: Optional[ArrayLike] = None,
        weight: Optional[float] = None,
        inference: Optional[Inference] = None,
        robot_temperature: Optional[float] = None,
        robot_horizon: Optional[int] = None,
        living_reward: Optional[float] = None,
        rollout_seed: Optional[int] = None,
        start: Start = None,
        horizon: Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[Combine] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[Init] = None,
        seed: Optional[int] = None,
        samples: Optional[int] = None,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        draws: Optional[int] = None,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
        baseline: Optional[Literal["start", "inaction", "stepwise"]] = None,
        auxiliary: Optional[Literal["random", "features"]] = None,
        auxiliary_count: Optional[int] = None,
        auxiliary_seed: Optional[int] = None,
        auxiliary_discount: Optional[float] = None,
        max_memory: Optional[Union[int, str]] = None,
        progress: bool = False,
    ) -> Evaluation: ...
    def value_iteration(
        self, theta: ArrayLike, horizon: Optional[int] = None, temperature: Optional[float] = None
    ) -> Tuple[FloatArray, FloatArray]:
        """(values [H + 1, S], policy [H, S, A]); hard at temperature 0."""
