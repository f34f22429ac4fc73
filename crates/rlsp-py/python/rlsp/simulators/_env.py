"""Calls into the environment for :func:`rlsp.simulators.tabular_mdp` and
:func:`rlsp.simulators.problem`: a reset or a failure reported as one
``InvalidInputError``, and the wrappers' state (TimeLimit's count, the
random generator) taken and put back around the enumeration's resets and
steps."""

from __future__ import annotations

from typing import Any, Callable, Dict, List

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


def _wrapper_state(env: Any) -> List[Any]:
    """Each wrapper's attributes (TimeLimit's elapsed steps, ...), to put
    back after the enumeration's resets and steps."""
    out = []
    u = env.unwrapped
    # The environment's own random generator too: the resets (and the
    # samples, reseeded for each pair) replace it; and MiniGrid's step
    # count, which its adapter leaves out of the state and zeroes (s_0's
    # value is the one consistent with s_0 whatever the adapter).
    rng = {k: v for k, v in vars(u).items() if k in ("_np_random", "_np_random_seed", "step_count")}
    if rng:
        out.append((_Fields(u, rng), rng))
    e = env
    while hasattr(e, "env") and e is not getattr(e, "unwrapped", e):
        try:
            out.append((e, dict(vars(e))))
        except TypeError:
            pass
        e = e.env
    return out


def _restore_wrappers(state: List[Any]) -> None:
    """Puts back what :func:`_wrapper_state` took."""
    for wrapper, values in state:
        if isinstance(wrapper, _Fields):
            vars(wrapper.obj).update(values)
            continue
        d = vars(wrapper)
        for k in [k for k in d if k not in values]:
            del d[k]
        d.update(values)


def _call(what: str, f: Callable[..., Any], *args: Any) -> Any:
    """``f(*args)``, its failure one ``InvalidInputError`` saying what it
    was for (the package's own errors pass through)."""
    try:
        return f(*args)
    except RlspError:
        raise
    except Exception as e:  # noqa: BLE001 - the simulator's or adapter's failure, reported once
        raise InvalidInputError(f"could not {what}: {type(e).__name__}: {e}") from e
