"""A one-tensor Adam for test-time fitting (refinement, the coverage fit of :mod:`glyph2vec.images.follow`)."""

from __future__ import annotations

import torch


class Adam:
    """Adam on one tensor, the same steps as ``torch.optim.Adam`` with its defaults (betas 0.9 and
    0.999, eps 1e-8): constructing ``torch.optim.Adam`` imports ``torch._dynamo`` (0.85 s here),
    more than a whole test-time refinement of a few glyphs takes."""

    def __init__(self, param: torch.Tensor, lr: float, betas: tuple = (0.9, 0.999), eps: float = 1e-8):
        self.param, self.lr, (self.beta1, self.beta2), self.eps = param, lr, betas, eps
        self.m, self.v, self.t = torch.zeros_like(param), torch.zeros_like(param), 0

    def zero_grad(self) -> None:
        self.param.grad = None

    @torch.no_grad()
    def step(self) -> None:
        g = self.param.grad
        self.t += 1
        self.m.mul_(self.beta1).add_(g, alpha=1 - self.beta1)
        self.v.mul_(self.beta2).addcmul_(g, g, value=1 - self.beta2)
        denom = (self.v.sqrt() / (1 - self.beta2 ** self.t) ** 0.5).add_(self.eps)
        self.param.addcdiv_(self.m, denom, value=-self.lr / (1 - self.beta1 ** self.t))
