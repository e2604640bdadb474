"""How far the training fonts' descenders reach below the baseline, in cap heights: the deepest of
``g j p q y`` in each font (its ink's bottom over its H's top), and the percentiles over the corpus; what
``glyph2vec.images.template.WRITE_BELOW`` leaves room for.

    python tools/descender_depth.py [--corpus ../shared/fonts/train]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont

DESCENDERS = "gjpqy"


def deepest(path: Path) -> float | None:
    """The deepest descender of a font, in cap heights below the baseline (None without an H or any of them)."""
    try:
        font = TTFont(str(path), lazy=True)
        cmap, glyphs = font.getBestCmap(), font.getGlyphSet()
    except Exception:  # noqa: BLE001 - a font that does not read is left out
        return None

    def bounds(ch):
        if ord(ch) not in cmap:
            return None
        pen = BoundsPen(glyphs)
        glyphs[cmap[ord(ch)]].draw(pen)
        return pen.bounds

    h = bounds("H")
    lows = [b[1] for b in map(bounds, DESCENDERS) if b is not None]
    if h is None or h[3] <= 0 or not lows:
        return None
    return -min(lows) / h[3]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", type=Path, default=Path("../shared/fonts/train"))
    a = ap.parse_args()
    depths = np.array([d for d in map(deepest, sorted(a.corpus.glob("*.[ot]tf"))) if d is not None])
    print(f"{len(depths)} fonts: deepest descender in cap heights: median {np.median(depths):.3f}, "
          + ", ".join(f"{q}th percentile {np.percentile(depths, q):.3f}" for q in (90, 95, 99))
          + f", max {depths.max():.3f}")


if __name__ == "__main__":
    main()
