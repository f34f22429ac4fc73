"""Type stubs of the native module ``rlsp._rlsp`` (re-exported by ``rlsp``)."""

from os import PathLike
from typing import Any, Callable, Dict, Iterator, List, Literal, Optional, Sequence, Tuple, Union, final

from typing_extensions import Self

import numpy as np
import numpy.typing as npt

_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]
#: None (the problem's own start), "known", "uniform", or a distribution [S].
_Start = Union[None, Literal["known", "uniform"], _ArrayLike]
_Prior = Literal["gaussian", "laplace", "none"]
_Combine = Literal["additive", "bayesian"]
_Method = Literal["spec", "deviation", "reachability", "aup", "rlsp"]
#: RLSP's inference ("gradient" is an older spelling of "gradient-ascent").
_Inference = Literal["gradient-ascent", "sampling", "nuts", "laplace", "gradient"]
_Init = Literal["random", "zero"]
#: None (the problem's own), a number of actions, or "auto" (the largest evidence).
_Horizon = Union[None, int, Literal["auto"]]
#: A reward: an array [F], a dict of feature name to weight (the others 0),
#: or the command line's text ("true", "spec", "broken_vases=-1", "-1,0,1,0").
_Theta = Union[_ArrayLike, Dict[str, float], str]

__all__ = [
    "ConflictReport",
    "Evaluation",
    "FAMILY_PATTERNS",
    "FeatureConflict",
    "InferenceResult",
    "JOINT_STEPS",
    "AskResult",
    "AskRound",
    "JointInference",
    "JointProblem",
    "LaplaceApproximation",
    "NutsSamples",
    "PROBLEM_NAMES",
    "PlanCheck",
    "PosteriorSamples",
    "Problem",
    "TabularMdp",
    "__version__",
    "_bench_gradient",
    "_mdp_from_rows",
    "_problem_by_name",
    "_problem_from_text",
    "_room_map",
    "choices",
    "defaults",
    "max_memory",
    "memory_budget",
    "options",
    "set_max_memory",
    "table1",
]

PROBLEM_NAMES: List[str]
JOINT_STEPS: int
FAMILY_PATTERNS: List[str]
__version__: str

def defaults() -> Dict[str, str]:
    """The library's default of every option, in words, by keyword name: what
    an argument left at None means."""

def options() -> List[Dict[str, Any]]:
    """Every option as the library declares it once for every front end:
    dicts with ``name``, ``kind``, ``expected``, ``choices``, ``default``,
    ``help``, ``value_name``, ``low``, ``high``, ``open``, ``commands`` and
    ``command_defaults``."""

def choices() -> Dict[str, List[str]]:
    """Every named choice's values, by keyword name (the command line's too)."""

def _mdp_from_rows(
    n_states: int,
    n_actions: int,
    noop: Optional[int],
    offsets: Any,
    cols: Any,
    probs: Any,
    features: Any,
    feature_names: Optional[List[str]],
    simulator: Any = None,
) -> "TabularMdp": ...
def _problem_by_name(name: str) -> "Problem": ...
def _problem_from_text(path: str, text: str) -> "Problem": ...
def _bench_gradient(problem: "Problem", theta: Any, n: int) -> float: ...
def _room_map(text: str) -> Tuple[List[List[Optional[str]]], Tuple[int, int, str]]:
    """A MiniGrid room's map read in the problem files' map language:
    (cells, agent), the rows of each cell's object name (None: floor) and
    the agent's (x, y, facing)."""

def set_max_memory(size: Union[None, int, str]) -> None:
    """Sets the memory budget (bytes, "100M", "8G"; None: the machine's memory)."""

def max_memory() -> Optional[int]:
    """The budget set by set_max_memory, or None."""

@final
class memory_budget:
    """``with memory_budget("2G"):`` a budget for the computations started on
    this thread inside the block (it holds on every worker thread they use);
    the previous one is back after it."""
    def __new__(cls, size: Union[int, str]) -> Self: ...
    def __enter__(self) -> "memory_budget": ...
    def __exit__(self, *exc: Any) -> bool: ...
    @property
    def bytes(self) -> int: ...

def table1(methods: Optional[List[_Method]] = None) -> List[Dict[str, Any]]:
    """Table 1 of the paper as the rows of ``rlsp table1 --json``: dicts with
    ``problem``, ``method`` and ``score``. ``methods``: any of "spec",
    "deviation", "reachability", "aup", "rlsp" (default: the paper's four);
    rows follow that order whatever the list's order."""

@final
class TabularMdp:
    """A finite MDP with linear state features.

    ``transitions``: a dense float array [S, A, S]; a scipy.sparse matrix or
    array [S*A, S] (row s*A + a, duplicates summed); or an integer array
    [S, A] of successors. ``features``: dense or scipy.sparse [S, F].
    """

    def __new__(
        cls,
        transitions: Any,
        features: Any,
        feature_names: Optional[List[str]] = None,
        noop: Optional[int] = None,
    ) -> Self: ...
    @staticmethod
    def from_seals(env: Any, feature_names: Optional[List[str]] = None, noop: Optional[int] = None) -> "TabularMdp":
        """A seals tabular environment: its transition_matrix and its
        observation_matrix as the features."""
    @staticmethod
    def from_gymnasium(env: Any, features: Any = None, **options: Any) -> "TabularMdp":
        """A Gymnasium environment as an MDP: its published table
        (env.unwrapped.P) exactly, or its states enumerated breadth-first
        through its own step (rlsp.simulators.tabular_mdp)."""
    @property
    def simulator(self) -> Any:
        """How the MDP was made from a simulator (rlsp.simulators.Enumeration), or None."""
    def state_index(self, env: Any) -> int:
        """The MDP's index of the environment's current state."""
    def restore(self, env: Any, i: int) -> None:
        """Puts the environment into the MDP's state i."""
    def to_seals(self, reward: Any, horizon: Any, initial_state_dist: Any = None) -> Any:
        """This MDP as seals' TabularModelPOMDP (rlsp.simulators.to_seals)."""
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
    def features(self) -> _FloatArray:
        """[S, F], a copy."""
    @property
    def transitions(self) -> Any:
        """scipy.sparse.csr_matrix [S*A, S]."""
    def reward(self, theta: _ArrayLike) -> _FloatArray:
        """r = Phi theta, [S]."""
    def soft_value_iteration(
        self, reward: _ArrayLike, horizon: int, temperature: float = 1.0
    ) -> Tuple[_FloatArray, _FloatArray]:
        """(values [H + 1, S], policy [H, S, A]) for a reward [S] or [H + 1, S]."""
    def hard_value_iteration(self, reward: _ArrayLike, horizon: int) -> Tuple[_FloatArray, _FloatArray]:
        """As soft_value_iteration at temperature 0 (max over actions)."""

@final
class InferenceResult:
    """Gradient ascent's result (Problem.infer)."""
    def __new__(cls, theta: Any, log_likelihood: float, steps: int, converged: bool, termination: str, trace_log_posterior: Any, trace_gradient_norm: Any, warnings: List[str]) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    theta: _FloatArray
    log_likelihood: float
    steps: int
    converged: bool
    termination: Literal["converged", "max_steps"]
    trace_log_posterior: _FloatArray
    trace_gradient_norm: _FloatArray
    #: why theta may not be the posterior mode (empty if none)
    warnings: List[str]

@final
class PosteriorSamples:
    """A Metropolis-Hastings chain's kept samples (Problem.sample)."""
    def __new__(cls, samples: Any, log_posteriors: Any, mean: Any, std: Any, ess: Any, acceptance_rate: float, warnings: List[str]) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    samples: _FloatArray
    log_posteriors: _FloatArray
    mean: _FloatArray
    std: _FloatArray
    ess: _FloatArray
    acceptance_rate: float
    #: why the posterior mean may not be reliable (low ESS, acceptance outside [0.1, 0.7])
    warnings: List[str]

@final
class NutsSamples:
    """The No-U-Turn sampler's chains (Problem.nuts)."""
    def __new__(cls, draws: Any, mean: Any, std: Any, quantiles: Any, ess_bulk: Any, ess_tail: Any, rhat: Any, divergences: List[int], tree_depths: Any, gradient_evaluations: int, warnings: List[str]) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    #: kept draws, [chains, draws, F]
    draws: _FloatArray
    mean: _FloatArray
    std: _FloatArray
    #: 5%, 50% and 95% quantiles, [F, 3]
    quantiles: _FloatArray
    ess_bulk: _FloatArray
    ess_tail: _FloatArray
    rhat: _FloatArray
    #: divergent transitions per chain
    divergences: List[int]
    #: tree depth of each kept draw, [chains, draws]
    tree_depths: _FloatArray
    gradient_evaluations: int
    warnings: List[str]

@final
class LaplaceApproximation:
    """The Laplace approximation at the posterior mode (Problem.laplace)."""
    def __new__(cls, mean: Any, std: Any, covariance: Any, correlations: Any, hessian: Any, log_evidence: float) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    mean: _FloatArray
    std: _FloatArray
    #: [F, F]
    covariance: _FloatArray
    #: [F, F]
    correlations: _FloatArray
    #: [F, F]
    hessian: _FloatArray
    log_evidence: float

@final
class FeatureConflict:
    """One feature's verdict: theta_Alice's marginal posterior against theta_spec."""
    def __new__(cls, feature: str, theta_spec: float, mean: float, std: float, lower: float, upper: float, p_opposite: Optional[float], verdict: str) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""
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

@final
class PlanCheck:
    """What the posterior's uncertainty does to the robot's plan."""
    def __new__(cls, samples: int, stays_optimal: float, expected_regret: float, regret_by_feature: List[float], most_plan_changing: Optional[str]) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""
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

@final
class ConflictReport:
    """``Problem.conflicts``: a verdict per feature and the plan check;
    ``report["plan"]`` reads the dict of ``rlsp conflicts --json``."""
    def __new__(cls, confidence: float, features: List["FeatureConflict"], plan: "PlanCheck") -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""
    @property
    def confidence(self) -> float: ...
    @property
    def features(self) -> List[FeatureConflict]: ...
    @property
    def plan(self) -> PlanCheck: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __getitem__(self, key: str, /) -> Any: ...

@final
class Evaluation:
    """A method scored by the paper's protocol (Problem.evaluate)."""
    def __new__(cls, method: str, score: float, achieved: float, best: float, theta: Any, theta_alice: Any, trajectory_states: Any, trajectory_actions: Any, policy: Any) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    method: str
    score: float
    achieved: float
    best: float
    theta: _FloatArray
    theta_alice: Optional[_FloatArray]
    trajectory_states: _IntArray
    trajectory_actions: _IntArray
    policy: _FloatArray

@final
class AskRound:
    """One question and its answer (AskResult.rounds); its fields are also
    read by name, ``round["answer"]``."""
    def __new__(cls, question: str, answer: str, score: Optional[float], kind: str, value: float, probability: float, ess: float, resampled: bool, posterior: Any) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    question: str
    answer: str
    score: Optional[float]
    kind: str
    value: float
    probability: float
    ess: float
    resampled: bool
    posterior: Dict[str, Tuple[float, float]]
    def __getitem__(self, key: str, /) -> Any: ...
    def __iter__(self) -> Iterator[str]: ...
    def keys(self) -> List[str]: ...

@final
class AskResult:
    """The questions asked and the robot's score before and after
    (Problem.ask); its fields are also read by name, ``result["rounds"]``."""
    def __new__(cls, rounds: List[AskRound], initial_score: Optional[float], score: Optional[float], feature_names: List[str]) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    rounds: List[AskRound]
    initial_score: Optional[float]
    score: Optional[float]
    feature_names: List[str]
    def __getitem__(self, key: str, /) -> Any: ...
    def __iter__(self) -> Iterator[str]: ...
    def keys(self) -> List[str]: ...

@final
class JointInference:
    """The joint inference over several observations (JointProblem.infer)."""
    def __new__(cls, theta_frame: Any, theta_task: Any, theta_person: Any, method: str, steps: Optional[int], converged: Optional[bool]) -> Self:
        """Rebuilds a result from its fields (what unpickling calls)."""

    theta_frame: _FloatArray
    theta_task: _FloatArray
    theta_person: _FloatArray
    method: str
    steps: Optional[int]
    converged: Optional[bool]

@final
class JointProblem:
    """Several observations of people who share a frame and each pursued a
    task of her own: person k's reward is theta_frame + theta_task[k]."""

    def __new__(
        cls,
        problems: Sequence[Problem],
        frame_prior_std: Optional[float] = None,
        task_prior: Optional[Literal["laplace", "gaussian", "shared"]] = None,
        task_prior_std: Optional[float] = None,
        *,
        prior_std: Optional[float] = None,
    ) -> Self: ...
    @staticmethod
    def from_file(
        path: Union[str, PathLike[str]],
        frame_prior_std: Optional[float] = None,
        task_prior: Optional[Literal["laplace", "gaussian", "shared"]] = None,
        task_prior_std: Optional[float] = None,
        *,
        prior_std: Optional[float] = None,
    ) -> JointProblem: ...
    @staticmethod
    def from_toml(
        text: str,
        path: str = "<toml>",
        frame_prior_std: Optional[float] = None,
        task_prior: Optional[Literal["laplace", "gaussian", "shared"]] = None,
        task_prior_std: Optional[float] = None,
        *,
        prior_std: Optional[float] = None,
    ) -> JointProblem: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...
    @property
    def feature_names(self) -> List[str]: ...
    @property
    def theta_frame_true(self) -> Optional[_FloatArray]: ...
    def log_likelihood_gradient(
        self, theta_frame: _ArrayLike, theta_task: _ArrayLike
    ) -> Tuple[float, Tuple[_FloatArray, _FloatArray]]: ...
    def infer(
        self,
        *,
        inference: Optional[str] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
        seed: Optional[int] = None,
        samples: Optional[int] = None,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        draws: Optional[int] = None,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
    ) -> JointInference: ...
    def evaluate(
        self,
        method: Optional[str] = None,
        *,
        combine: Optional[str] = None,
        theta_true: Optional[_ArrayLike] = None,
        weight: Optional[float] = None,
        inference: Optional[str] = None,
        robot_temperature: Optional[float] = None,
        robot_horizon: Optional[int] = None,
        living_reward: Optional[float] = None,
        rollout_seed: Optional[int] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
        seed: Optional[int] = None,
        samples: Optional[int] = None,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        draws: Optional[int] = None,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
    ) -> Evaluation: ...

@final
class Problem:
    """An RLSP problem: a world, Alice's start, horizon and temperature, the
    observed state, and the specified and true rewards. Without an
    initial_state Alice's start is uniform."""

    def __new__(
        cls,
        mdp: TabularMdp,
        observed_state: int,
        horizon: int,
        theta_spec: _ArrayLike,
        theta_true: Optional[_ArrayLike] = None,
        initial_state: Union[None, int, Literal["uniform"], _ArrayLike] = None,
        temperature: float = 1.0,
        name: str = "custom",
    ) -> Self: ...
    @staticmethod
    def from_gymnasium(env: Any, features: Any = None, **options: Any) -> "Problem":
        """A Gymnasium environment as a problem: s_0 its current state, Alice
        from its reset state(s) (rlsp.simulators.problem)."""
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
    def start(self) -> _FloatArray:
        """Alice's start distribution [S]."""
    @property
    def horizon(self) -> int: ...
    @property
    def temperature(self) -> float: ...
    @property
    def theta_spec(self) -> _FloatArray: ...
    @property
    def theta_true(self) -> Optional[_FloatArray]: ...
    @property
    def feature_names(self) -> List[str]: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def transitions(self) -> Any: ...
    @property
    def features(self) -> _FloatArray: ...
    def render(self, state: int, env: Any = None) -> Any:
        """The state drawn: a built-in world's as text (to_toml() has the
        problem-file maps that ``rlsp show`` draws); a Gymnasium problem's by
        ``env.render()`` at that state, the environment put back."""
    def log_likelihood(
        self,
        theta: Optional[_Theta] = None,
        start: _Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
        *,
        reward: Optional[_ArrayLike] = None,
    ) -> float:
        """log p(s_0 | theta), or log p(s_0 | r) for ``reward=`` r per state [S]."""
    def posterior_marginals(
        self,
        theta: _Theta,
        start: _Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> _FloatArray:
        """p(s_t = s | s_0, theta), [H + 1, S]; rows sum to 1."""
    def start_posterior(
        self,
        theta: _Theta,
        top: int = 5,
        start: _Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> Tuple[_IntArray, _FloatArray]:
        """(states [k], probabilities [k]) of the top most probable starts
        p(s_{-H} | s_0, theta), most probable first."""
    def most_likely_past(
        self,
        theta: _Theta,
        start: _Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> Tuple[_IntArray, _IntArray, float]:
        """(states [H + 1], actions [H], joint log-probability) of the most
        probable past ending at s_0."""
    def feature_counts(
        self,
        theta: _Theta,
        start: _Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
    ) -> Dict[str, _FloatArray]:
        """{"past", "free", "correction"}: [F] each; (past - free +
        correction) / temperature is the gradient of log_likelihood."""
    def choose_horizon(
        self,
        max_horizon: Optional[int] = None,
        *,
        start: _Start = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
    ) -> Tuple[int, _FloatArray]:
        """(H with the largest Laplace evidence, ln evidence [max_horizon] for
        H = 1..max_horizon, NaN where s_0 is unreachable); max_horizon
        defaults to max(2 H, 20) as ``--horizon auto`` searches."""
    def horizon_evidence(
        self,
        theta: _Theta,
        max_horizon: int,
        start: _Start = None,
        temperature: Optional[float] = None,
    ) -> _FloatArray:
        """log p(s_0 | theta, H) for H = 0..max_horizon from one pass,
        ``[max_horizon + 1]``, -inf where s_0 is unreachable in H steps."""
    def log_likelihood_gradient(
        self,
        theta: Optional[_Theta] = None,
        start: _Start = None,
        horizon: Optional[int] = None,
        temperature: Optional[float] = None,
        algorithm: Literal["adjoint", "dp"] = "adjoint",
        *,
        reward: Optional[_ArrayLike] = None,
    ) -> Tuple[float, _FloatArray]:
        """(log p, gradient [F]) in theta, or (log p, d log p / d r [S]) for
        ``reward=`` r per state [S]."""
    def infer(
        self,
        *,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[_Combine] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
        seed: Optional[int] = None,
        answer_log: Optional[Union[str, PathLike[str]]] = None,
        progress: bool = False,
    ) -> InferenceResult: ...
    def sample(
        self,
        samples: Optional[int] = None,
        *,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        seed: Optional[int] = None,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[_Combine] = None,
        answer_log: Optional[Union[str, PathLike[str]]] = None,
        progress: bool = False,
    ) -> PosteriorSamples: ...
    def nuts(
        self,
        draws: Optional[int] = None,
        *,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
        seed: Optional[int] = None,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[_Combine] = None,
        answer_log: Optional[Union[str, PathLike[str]]] = None,
        progress: bool = False,
    ) -> NutsSamples: ...
    def laplace(
        self,
        *,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
        seed: Optional[int] = None,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[_Combine] = None,
        answer_log: Optional[Union[str, PathLike[str]]] = None,
        progress: bool = False,
    ) -> LaplaceApproximation: ...
    def conflicts(
        self,
        method: Optional[Literal["nuts", "laplace", "sampling"]] = None,
        *,
        inference: Optional[Literal["nuts", "laplace", "sampling"]] = None,
        confidence: Optional[float] = None,
        draws: Optional[int] = None,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
        seed: Optional[int] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
        samples: Optional[int] = None,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        progress: bool = False,
    ) -> ConflictReport: ...
    def ask(
        self,
        queries: Optional[int] = None,
        *,
        answer: Union[Callable[[Dict[str, Any]], Union[str, int]], Literal["browser"], None] = None,
        acquisition: Optional[Literal["evoi", "information", "volume", "random"]] = None,
        questions: Optional[Literal["comparisons", "features", "both"]] = None,
        candidates: Optional[int] = None,
        risk: Optional[str] = None,
        inference: Optional[Literal["nuts", "laplace", "sampling"]] = None,
        draws: Optional[int] = None,
        tune: Optional[int] = None,
        chains: Optional[int] = None,
        seed: Optional[int] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
        samples: Optional[int] = None,
        burn_in: Optional[int] = None,
        step_size: Optional[float] = None,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        host: Optional[str] = None,
        port: Optional[int] = None,
        log: Optional[Union[str, PathLike[str]]] = None,
        resume: Optional[bool] = None,
        sessions: Optional[int] = None,
        on_ready: Optional[Callable[[List[str]], Any]] = None,
        progress: bool = False,
    ) -> Union[AskResult, List[AskResult]]:
        """Asks the questions worth most, each reply updating the posterior.
        ``answer`` is given each question as a dict and returns a reply; if it
        raises an ``Exception``, the session ends with ``rlsp.RlspError`` (the
        callback's exception its ``__cause__``), whose ``partial`` holds the
        rounds so far, as a refused reply's ``InvalidInputError`` does."""
    def evaluate(
        self,
        method: Optional[Union[_Method, Literal["theta"]]] = None,
        *,
        theta: Optional[_Theta] = None,
        theta_alice: Optional[Union[_ArrayLike, Dict[str, float], str, PathLike[str]]] = None,
        reward: Optional[_ArrayLike] = None,
        weight: Optional[float] = None,
        inference: Optional[_Inference] = None,
        robot_temperature: Optional[float] = None,
        robot_horizon: Optional[int] = None,
        living_reward: Optional[float] = None,
        rollout_seed: Optional[int] = None,
        start: _Start = None,
        horizon: _Horizon = None,
        temperature: Optional[float] = None,
        prior: Optional[_Prior] = None,
        prior_std: Optional[float] = None,
        combine: Optional[_Combine] = None,
        learning_rate: Optional[float] = None,
        steps: Optional[int] = None,
        tolerance: Optional[float] = None,
        init: Optional[_Init] = None,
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
        risk: Optional[str] = None,
        max_memory: Optional[Union[int, str]] = None,
        answer_log: Optional[Union[str, PathLike[str]]] = None,
        progress: bool = False,
    ) -> Evaluation: ...
    def value_iteration(
        self, theta: _ArrayLike, horizon: Optional[int] = None, temperature: Optional[float] = None
    ) -> Tuple[_FloatArray, _FloatArray]:
        """(values [H + 1, S], policy [H, S, A]); hard at temperature 0."""
