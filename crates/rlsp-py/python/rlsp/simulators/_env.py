"""Calls into the environment for :func:`rlsp.simulators.tabular_mdp` and
:func:`rlsp.simulators.problem`: a reset or a failure reported as one
``InvalidInputError``, and the wrappers' state (TimeLimit's count, a
running mean, the random generator) copied and put back around the
enumeration's resets and steps and the rollouts."""

from __future__ import annotations

import copy
from typing import Any, Callable, Dict, List

import numpy as np

from rlsp.errors import InvalidInputError, RlspError


def _reset(env: Any, seed: int) -> Any:
    """``env.reset(seed=seed)``'s observation; a failure, or a return that
    is not ``(obs, info)``, one ``InvalidInputError``."""
    out = _call(f"reset the environment with seed {seed}", lambda: env.reset(seed=seed))
    if not isinstance(out, tuple) or len(out) != 2:
        raise InvalidInputError(
            f"env.reset(seed={seed}) returned {type(out).__name__} {out!r:.60}, not (observation, info) as Gymnasium's reset does"
        )
    return out[0]


class _Fields:
    """Some attributes of an object, put back alone by
    :func:`_restore_wrappers` (the others are the adapter's)."""

    def __init__(self, obj: Any, fields: Dict[str, Any]) -> None:
        self.obj, self.fields = obj, fields


def _is_env(value: Any) -> bool:
    return hasattr(value, "unwrapped") and hasattr(value, "step") and hasattr(value, "reset")


def _kept(value: Any) -> bool:
    """Values put back as the same object: environments (a wrapper's
    ``env``), spaces (configuration, which the enumeration never samples)
    and random generators (their state is put back in place, so whoever
    holds the generator keeps it)."""
    if isinstance(value, (np.random.Generator, np.random.RandomState)) or _is_env(value):
        return True
    try:
        from gymnasium.spaces import Space
    except ImportError:  # pragma: no cover - gymnasium is how environments get here
        return False
    return isinstance(value, Space)


def _rng_state(value: Any) -> Any:
    if isinstance(value, np.random.Generator):
        return value.bit_generator.state
    if isinstance(value, np.random.RandomState):
        return value.get_state()
    return None


def _set_rng_state(value: Any, state: Any) -> None:
    if isinstance(value, np.random.Generator):
        value.bit_generator.state = state
    else:
        value.set_state(state)


class _Saved:
    """An object's attributes as they were: each copied (deep), so that
    what the enumeration's resets and steps do in place (a running mean
    updated, a deque of frames appended to) never reaches the copy, and
    copied again when put back, so that it can be put back more than once.
    Environments and spaces are kept as the same objects; a random
    generator too, its state put back into it."""

    def __init__(self, values: Dict[str, Any], stack: List[Any]) -> None:
        self.values: Dict[str, Any] = {}
        self.rngs: Dict[str, Any] = {}
        # The wrapper stack's environments stay themselves inside the
        # copies too (an attribute holding a tuple of them, a callback
        # bound to one).
        self._memo = {id(v): v for v in stack}
        self._memo.update({id(v): v for v in values.values() if _kept(v)})
        for k, v in values.items():
            state = _rng_state(v)
            if state is not None:
                self.rngs[k] = state
            self.values[k] = self._copy(v)

    def _copy(self, value: Any) -> Any:
        if _kept(value):
            return value
        try:
            return copy.deepcopy(value, dict(self._memo))
        except Exception:  # noqa: BLE001 - an attribute that cannot be copied (a window, a lock) is put back as itself
            return value

    def put_back(self, d: Dict[str, Any], exact: bool) -> None:
        """Puts the attributes back into ``d`` (``exact``: and removes the
        ones added since)."""
        if exact:
            for k in [k for k in d if k not in self.values]:
                del d[k]
        for k, v in self.values.items():
            d[k] = self._copy(v)
            state = self.rngs.get(k)
            if state is not None:
                _set_rng_state(v, state)


def _wrapper_state(env: Any) -> List[Any]:
    """Each wrapper's attributes (TimeLimit's elapsed steps, a running
    mean, a deque of frames, ...), copied, to put back after the
    enumeration's resets and steps."""
    out: List[Any] = []
    u = env.unwrapped
    stack = [env, u]
    e = env
    while hasattr(e, "env") and e is not getattr(e, "unwrapped", e):
        e = e.env
        stack.append(e)
    # The environment's own random generator too: the resets (and the
    # samples, reseeded for each pair) replace it; and MiniGrid's step
    # count, which its adapter leaves out of the state and zeroes (s_0's
    # value is the one consistent with s_0 whatever the adapter).
    rng = {k: v for k, v in vars(u).items() if k in ("_np_random", "_np_random_seed", "step_count")}
    if rng:
        out.append((_Fields(u, rng), _Saved(rng, stack)))
    e = env
    while hasattr(e, "env") and e is not getattr(e, "unwrapped", e):
        try:
            values = vars(e)
        except TypeError:
            values = None
        if values is not None:
            out.append((e, _Saved(values, stack)))
        e = e.env
    return out


def _restore_wrappers(state: List[Any]) -> None:
    """Puts back what :func:`_wrapper_state` took (fresh copies: it can be
    put back again)."""
    for wrapper, saved in state:
        if isinstance(wrapper, _Fields):
            saved.put_back(vars(wrapper.obj), exact=False)
        else:
            saved.put_back(vars(wrapper), exact=True)


def _call(what: str, f: Callable[..., Any], *args: Any) -> Any:
    """``f(*args)``, its failure one ``InvalidInputError`` saying what it
    was for (the package's own errors pass through)."""
    try:
        return f(*args)
    except RlspError:
        raise
    except Exception as e:  # noqa: BLE001 - the simulator's or adapter's failure, reported once
        raise InvalidInputError(f"could not {what}: {type(e).__name__}: {e}") from e
