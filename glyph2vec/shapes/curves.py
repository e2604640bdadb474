"""The curves file: glyph2vec's versioned JSON representation of glyphs.

It is what the models emit and what the back end (render, export) consumes::

    {
      "format": "glyph2vec-curves",
      "format_version": 1,
      "v": 16, "p": 6,
      "features": ["x^2", "xy", "y^2", "x", "y", "1"],
      "convention": {"version": 1, "canvas": 64, "baseline_y": 0.5, ...},
      "glyphs": {"A": [[[a, b, c, d, e, f], ... p curves], ... v primitives], ...}
    }

``d_ij(x, y) = a x^2 + b xy + c y^2 + d x + e y + f`` in field coordinates
(see :mod:`glyph2vec.shapes.convention`); a glyph is ``min_i max_j d_ij <= 0``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .convention import CONVENTION_VERSION, DEFAULT, Convention
from ..charsets import is_glyph_key
from ..errors import Glyph2vecError
from ..files import write_atomic
from ..limits import MAX_COEFFICIENT, MAX_CURVES, MAX_CURVES_FILE_BYTES, MAX_GLYPHS, MAX_PRIMITIVES

FORMAT = "glyph2vec-curves"
FORMAT_VERSION = 1
FEATURE_NAMES = ("x^2", "xy", "y^2", "x", "y", "1")


class CurvesError(Glyph2vecError, ValueError):
    """A curves file is malformed; the message names the file and the problem."""


@dataclass(frozen=True)
class Curves:
    """Curve parameters per glyph key (a character; a ligature's characters, ``fi``; an alternate,
    ``a 1``: :mod:`glyph2vec.charsets`): each value is a float32 array (v, p, 6)."""

    glyphs: dict = field(default_factory=dict)
    v: int = 16
    p: int = 6

    def __post_init__(self):
        for ch, P in self.glyphs.items():
            if not is_glyph_key(ch):
                raise CurvesError(f"glyph key {ch!r} is not a character, a ligature's characters, or either "
                                  "with a sample number ('a 1')")
            if np.shape(P) != (self.v, self.p, 6):
                raise CurvesError(f"glyph {ch!r} has shape {np.shape(P)}, expected ({self.v}, {self.p}, 6)")
            if not np.all(np.isfinite(P)):
                raise CurvesError(f"glyph {ch!r} has non-finite parameters")
            if np.abs(P).max(initial=0.0) > MAX_COEFFICIENT:
                raise CurvesError(f"glyph {ch!r} has parameters over {MAX_COEFFICIENT:g} in size")

    def to_json(self, convention: Convention = DEFAULT) -> str:
        doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "v": self.v, "p": self.p,
               "features": list(FEATURE_NAMES),
               "convention": {"version": CONVENTION_VERSION, **asdict(convention)},
               "glyphs": {ch: np.round(np.asarray(P, dtype=np.float64), 7).tolist()
                          for ch, P in sorted(self.glyphs.items())}}
        return json.dumps(doc, indent=1)


def save_curves(curves: Curves, path: Path) -> None:
    write_atomic(path, curves.to_json() + "\n")


def _shown(value) -> str:
    """A JSON value as a message shows it: ``7``, ``"1" (a string)``, ``null``."""
    return json.dumps(value) + (" (a string)" if isinstance(value, str) else "")


def load_curves(path: Path) -> Curves:
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_CURVES_FILE_BYTES:
            raise CurvesError(f"{path}: {size / 1e6:.0f} MB is too large a curves file "
                              f"(at most {MAX_CURVES_FILE_BYTES // 1_000_000} MB)")
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CurvesError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise CurvesError(f"{path}: not a JSON file ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise CurvesError(f"{path}: not a glyph2vec curves file (no \"format\": \"{FORMAT}\")")
    version = doc.get("format_version")
    if type(version) is not int or version != FORMAT_VERSION:
        raise CurvesError(f"{path}: curves format version {_shown(version)}, expected the number {FORMAT_VERSION}")
    conv = doc.get("convention", {})
    version = conv.get("version") if isinstance(conv, dict) else None
    if type(version) is not int or version != CONVENTION_VERSION:
        raise CurvesError(f"{path}: convention version {_shown(version)}, expected the number {CONVENTION_VERSION}")
    try:
        v, p = int(doc["v"]), int(doc["p"])
        if not (1 <= v <= MAX_PRIMITIVES and 1 <= p <= MAX_CURVES):
            raise CurvesError(f"{path}: {v} shapes of {p} curves a glyph; at most {MAX_PRIMITIVES} shapes of "
                              f"{MAX_CURVES} curves")
        if not isinstance(doc["glyphs"], dict):
            raise TypeError("\"glyphs\" is not an object")
        if len(doc["glyphs"]) > MAX_GLYPHS:
            raise CurvesError(f"{path}: {len(doc['glyphs'])} glyphs; at most {MAX_GLYPHS}")
        glyphs = {ch: np.asarray(P, dtype=np.float32) for ch, P in doc["glyphs"].items()}
    except CurvesError:
        raise
    except (KeyError, TypeError, ValueError, OverflowError) as exc:
        raise CurvesError(f"{path}: malformed curves file ({type(exc).__name__}: {exc})") from None
    try:
        return Curves(glyphs, v, p)
    except CurvesError as exc:
        raise CurvesError(f"{path}: {exc}") from None


# --------------------------------------------------------------------------- analytic shapes
# Building blocks for examples and tests: each returns curves (k, 6) that bound a
# convex-ish region; ``glyph`` pads primitives to (v, p, 6).

#: A curve that is negative everywhere: pads a primitive without constraining it.
NEUTRAL_CURVE = (0.0, 0.0, 0.0, 0.0, 0.0, -1.0)
#: A curve that is positive everywhere: an unused primitive.
EMPTY_CURVE = (0.0, 0.0, 0.0, 0.0, 0.0, 1.0)


def disc(cx: float, cy: float, r: float, inside: bool = True) -> list:
    """(x-cx)^2 + (y-cy)^2 - r^2 <= 0 (or >= 0 with inside=False)."""
    c = [1.0, 0.0, 1.0, -2 * cx, -2 * cy, cx * cx + cy * cy - r * r]
    return [c if inside else [-t for t in c]]


def box(x0: float, y0: float, x1: float, y1: float) -> list:
    """Axis-aligned rectangle as four lines."""
    return [[0, 0, 0, -1, 0, x0], [0, 0, 0, 1, 0, -x1], [0, 0, 0, 0, -1, y0], [0, 0, 0, 0, 1, -y1]]


def half_plane(nx: float, ny: float, c: float) -> list:
    """nx x + ny y + c <= 0."""
    return [[0, 0, 0, nx, ny, c]]


def glyph(primitives: list, v: int = 16, p: int = 6) -> np.ndarray:
    """Primitives (lists of curves) -> parameters (v, p, 6), padded with neutral/empty curves."""
    if len(primitives) > v:
        raise CurvesError(f"{len(primitives)} primitives do not fit in v={v}")
    P = np.tile(np.asarray(EMPTY_CURVE, dtype=np.float32), (v, p, 1))
    for i, curves in enumerate(primitives):
        if len(curves) > p:
            raise CurvesError(f"primitive {i} has {len(curves)} curves, more than p={p}")
        P[i] = NEUTRAL_CURVE
        P[i, :len(curves)] = np.asarray(curves, dtype=np.float32)
    return P


def example_shapes() -> dict:
    """Analytic test shapes, placed on the convention's cap height (y -0.625 .. 0.5)."""
    cy = -0.0625  # middle of the cap height
    return {
        "O": glyph([disc(0, cy, 0.55) + disc(0, cy, 0.3, inside=False)]),  # ring with a hole
        "D": glyph([disc(0, cy, 0.56)]),  # disc
        "H": glyph([box(-0.5, -0.625, 0.5, 0.5)]),  # square
        "B": glyph([disc(-0.22, cy, 0.4), disc(0.22, cy, 0.4)]),  # two overlapping discs
        "L": glyph([box(-0.45, -0.625, -0.2, 0.5), box(-0.45, 0.27, 0.4, 0.5)]),  # concave corner
        "J": glyph([box(0.1, -0.625, 0.32, 0.35),  # stem through the baseline: a descender
                    disc(-0.05, 0.35, 0.37) + disc(-0.05, 0.35, 0.15, inside=False) + half_plane(0, -1, 0.35)]),
    }
