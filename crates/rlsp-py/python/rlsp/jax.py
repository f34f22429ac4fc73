"""log p(s_0 | r) as a JAX function of the reward per state, with the exact
gradient of the adjoint pass as its derivative (``jax.custom_vjp``), so any
JAX reward model r = g_w(phi) trains by the chain rule::

    import jax, rlsp, rlsp.jax
    p = rlsp.Problem.by_name("room/default")
    log_p = rlsp.jax.log_likelihood(p)
    phi = jax.numpy.asarray(p.features)
    loss = lambda w: -log_p(phi @ w)
    jax.grad(loss)(jax.numpy.zeros(p.mdp.n_features))

The computation runs in rlsp (on the host, without the GIL) through
``jax.pure_callback``; it works under ``jit`` and ``grad`` and, one reward at
a time, under ``vmap``. A reward that is not finite raises
``rlsp.InvalidInputError`` where the reward is concrete; inside ``jit``, an
error of rlsp's (a non-finite reward, a value function that overflows)
reaches the caller as JAX's runtime error carrying rlsp's message. Values are computed in float64 and returned in the
reward's dtype (enable ``jax_enable_x64`` for float64 end to end).
"""

from __future__ import annotations

from typing import Any, Callable, Optional

import jax
import jax.numpy as jnp
import numpy as np

from rlsp.errors import InvalidInputError

__all__ = ["log_likelihood"]


def log_likelihood(
    problem: Any,
    *,
    start: Any = None,
    horizon: Optional[int] = None,
    temperature: Optional[float] = None,
) -> Callable[[Any], Any]:
    """``f(reward [S]) -> log p(s_0 | reward)`` for ``problem`` (keywords as
    ``Problem.log_likelihood``), differentiable in ``reward``."""
    n = problem.mdp.n_states
    options = {"start": start, "horizon": horizon, "temperature": temperature}

    def value(r: np.ndarray) -> np.ndarray:
        return np.asarray(problem.log_likelihood(reward=np.asarray(r, dtype=np.float64), **options), dtype=r.dtype)

    def value_and_gradient(r: np.ndarray) -> Any:
        lp, g = problem.log_likelihood_gradient(reward=np.asarray(r, dtype=np.float64), **options)
        return np.asarray(lp, dtype=r.dtype), np.asarray(g, dtype=r.dtype)

    def check(r: Any) -> None:
        if jnp.shape(r) != (n,):
            raise InvalidInputError(f"reward must be [S] = [{n}], got shape {tuple(jnp.shape(r))}")
        if not isinstance(r, jax.core.Tracer):
            # Outside jit the reward is at hand: its errors come out as
            # rlsp's (inside, an error in the callback reaches the caller
            # as XLA's runtime error, with rlsp's message in it).
            if not np.all(np.isfinite(np.asarray(r))):
                raise InvalidInputError("the reward must be finite")

    @jax.custom_vjp
    def f(r: Any) -> Any:
        check(r)
        return jax.pure_callback(value, jax.ShapeDtypeStruct((), r.dtype), r, vmap_method="sequential")

    def forward(r: Any) -> Any:
        check(r)
        shapes = (jax.ShapeDtypeStruct((), r.dtype), jax.ShapeDtypeStruct((n,), r.dtype))
        lp, g = jax.pure_callback(value_and_gradient, shapes, r, vmap_method="sequential")
        return lp, g

    def backward(g: Any, cotangent: Any) -> Any:
        return (cotangent * g,)

    f.defvjp(forward, backward)
    return f
