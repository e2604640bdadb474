"""LPIPS (Zhang et al., 2018, the AlexNet variant), an optional perceptual score for ``evaluate transfer``.

LPIPS needs pretrained weights that this project cannot ship or fetch: torchvision's AlexNet
(``alexnet-owt-7be5be79.pth``) and the LPIPS linear layers (``alex.pth`` of the ``lpips``
package, v0.1). A user who has both files passes them (``--lpips ALEXNET LIN``); nothing here
downloads anything. Both load with ``torch.load(weights_only=True)``.

Distance of two images: each goes through AlexNet's five ReLU stages; every stage's features are
normalised to unit length along the channels, their squared difference is weighted per channel
by the linear layer, averaged over space, and the five stages are summed.
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn

from ..errors import Glyph2vecError

#: The LPIPS input scaling (images in [-1, 1]).
SHIFT = (-0.030, -0.088, -0.188)
SCALE = (0.458, 0.448, 0.450)
#: AlexNet's stages: (in, out, kernel, stride, padding, max-pool before it).
STAGES = ((3, 64, 11, 4, 2, False), (64, 192, 5, 1, 2, True), (192, 384, 3, 1, 1, True),
          (384, 256, 3, 1, 1, False), (256, 256, 3, 1, 1, False))
#: torchvision's ``features`` indices of the five convolutions.
TORCHVISION_CONVS = (0, 3, 6, 8, 10)
EPS = 1e-10


class LPIPSWeightsError(Glyph2vecError):
    """The LPIPS weight files are missing or not what LPIPS needs."""


class LPIPS(nn.Module):
    def __init__(self):
        super().__init__()
        self.convs = nn.ModuleList(nn.Conv2d(i, o, k, s, p) for i, o, k, s, p, _ in STAGES)
        self.lins = nn.ModuleList(nn.Conv2d(o, 1, 1, bias=False) for _, o, *_ in STAGES)
        self.register_buffer("shift", torch.tensor(SHIFT).view(1, 3, 1, 1))
        self.register_buffer("scale", torch.tensor(SCALE).view(1, 3, 1, 1))

    @classmethod
    def from_files(cls, alexnet: Path, lin: Path) -> "LPIPS":
        """Load torchvision's AlexNet weights and the LPIPS linear layers."""
        m = cls()
        a, b = _load(alexnet), _load(lin)
        state = {}
        for k, idx in enumerate(TORCHVISION_CONVS):
            for part in ("weight", "bias"):
                key = f"features.{idx}.{part}"
                if key not in a:
                    raise LPIPSWeightsError(f"{alexnet}: not torchvision's AlexNet weights (no {key})")
                state[f"convs.{k}.{part}"] = a[key]
            key = f"lin{k}.model.1.weight"
            if key not in b:
                raise LPIPSWeightsError(f"{lin}: not the LPIPS AlexNet linear layers (no {key})")
            state[f"lins.{k}.weight"] = b[key]
        try:
            m.load_state_dict({**state, "shift": m.shift, "scale": m.scale})
        except RuntimeError as exc:
            raise LPIPSWeightsError(f"{alexnet}, {lin}: weights of the wrong shape "
                                    f"({str(exc).splitlines()[-1].strip()[:120]})") from None
        return m.eval()

    def forward(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        """Distances of images (N, 1 or 3, H, W) in [0, 1] (paper = 1): (N,)."""
        fa, fb = self._prep(a), self._prep(b)
        total = torch.zeros(a.shape[0], device=a.device)
        for (conv, lin, stage) in zip(self.convs, self.lins, STAGES):
            if stage[5]:
                fa, fb = nn.functional.max_pool2d(fa, 3, 2), nn.functional.max_pool2d(fb, 3, 2)
            fa, fb = torch.relu(conv(fa)), torch.relu(conv(fb))
            na = fa / (fa.pow(2).sum(1, keepdim=True).sqrt() + EPS)
            nb = fb / (fb.pow(2).sum(1, keepdim=True).sqrt() + EPS)
            total = total + lin((na - nb) ** 2).mean(dim=(1, 2, 3))
        return total

    def _prep(self, x: torch.Tensor) -> torch.Tensor:
        x = x.float()
        if x.shape[1] == 1:
            x = x.expand(-1, 3, -1, -1)
        return (2 * x - 1 - self.shift) / self.scale


def _load(path: Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise LPIPSWeightsError(f"{path}: no such weights file")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - torch raises many kinds for a foreign file
        raise LPIPSWeightsError(f"{path}: not a weights file torch can read safely ({type(exc).__name__})") from None
    if isinstance(blob, dict) and "state_dict" in blob:
        blob = blob["state_dict"]
    if not isinstance(blob, dict):
        raise LPIPSWeightsError(f"{path}: holds no weights")
    return blob
