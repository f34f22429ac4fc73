"""log p(s_0 | r) as a PyTorch function of the reward per state, with the
exact gradient of the adjoint pass as its backward
(``torch.autograd.Function``), so any PyTorch reward model r = g_w(phi)
trains by the chain rule::

    import torch, rlsp, rlsp.torch
    p = rlsp.Problem.by_name("room/default")
    model = torch.nn.Sequential(torch.nn.Linear(p.mdp.n_features, 16), torch.nn.Tanh(), torch.nn.Linear(16, 1))
    phi = torch.as_tensor(p.features, dtype=torch.float64)
    loss = -rlsp.torch.log_likelihood(p, model(phi).squeeze(-1))
    loss.backward()

The computation runs in rlsp, on the CPU, in float64; the result has the
reward's dtype and device. PyTorch is optional: this module needs it, the
rest of the package does not.
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np
import torch

from rlsp.errors import InvalidInputError

__all__ = ["log_likelihood"]


class _LogLikelihood(torch.autograd.Function):
    @staticmethod
    def forward(ctx: Any, reward: torch.Tensor, problem: Any, options: Dict[str, Any]) -> torch.Tensor:  # type: ignore[override]
        r = reward.detach().to("cpu", torch.float64).numpy()
        lp, g = problem.log_likelihood_gradient(reward=np.ascontiguousarray(r), **options)
        ctx.save_for_backward(torch.as_tensor(g).to(reward))
        return torch.as_tensor(lp, dtype=reward.dtype, device=reward.device)

    @staticmethod
    def backward(ctx: Any, grad_output: torch.Tensor) -> Any:  # type: ignore[override]
        (g,) = ctx.saved_tensors
        return grad_output * g, None, None


def log_likelihood(
    problem: Any,
    reward: torch.Tensor,
    *,
    start: Any = None,
    horizon: Optional[int] = None,
    temperature: Optional[float] = None,
) -> torch.Tensor:
    """log p(s_0 | reward) for a reward per state ``[S]`` (keywords as
    ``Problem.log_likelihood``), differentiable in ``reward``."""
    n = problem.mdp.n_states
    if tuple(reward.shape) != (n,):
        raise InvalidInputError(f"reward must be [S] = [{n}], got shape {tuple(reward.shape)}")
    options = {"start": start, "horizon": horizon, "temperature": temperature}
    return _LogLikelihood.apply(reward, problem, options)
