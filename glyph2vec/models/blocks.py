"""Building blocks shared by every model kind: the ResNet-style image encoder and MLPs."""

from __future__ import annotations

import torch.nn as nn
import torch.nn.functional as F

#: Negative slope of every leaky ReLU (the paper's choice of activation).
LEAK = 0.2


class BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.skip = None
        if stride != 1 or cin != cout:
            self.skip = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.leaky_relu(self.bn1(self.conv1(x)), LEAK)
        y = self.bn2(self.conv2(y))
        return F.leaky_relu(y + (x if self.skip is None else self.skip(x)), LEAK)


class Encoder(nn.Module):
    """ResNet-style image encoder: (B, channels, S, S) in [0, 1] -> (B, latent)."""

    def __init__(self, width: int, blocks: tuple, latent: int, canvas: int, channels: int = 1):
        super().__init__()
        self.stem = nn.Sequential(nn.Conv2d(channels, width, 3, 2, 1, bias=False), nn.BatchNorm2d(width),
                                  nn.LeakyReLU(LEAK))  # S -> S/2
        layers, cin = [], width
        for i, n in enumerate(blocks):
            cout = width * 2 ** i
            for k in range(n):
                layers.append(BasicBlock(cin, cout, 2 if (k == 0 and i > 0) else 1))
                cin = cout
        self.stages = nn.Sequential(*layers)
        side = canvas // 2 // 2 ** (len(blocks) - 1)
        self.fc = nn.Linear(cin * side * side, latent)  # keeps where things are

    def forward(self, img):
        x = self.stages(self.stem(img * 2.0 - 1.0))  # (B, C, side, side)
        return self.fc(x.flatten(1))  # (B, latent)


def mlp(sizes: list[int]) -> nn.Sequential:
    """Fully connected layers ``sizes[0] -> ... -> sizes[-1]``, leaky ReLU between them (not after the last)."""
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        if i:
            layers.append(nn.LeakyReLU(LEAK))
        layers.append(nn.Linear(a, b))
    return nn.Sequential(*layers)
