"""Add the median side bearings of the training fonts to glyph2vec/char_metrics.json.

    python tools/spacing.py ../shared/fonts/train [every]

For each character: the median over the fonts (every ``every``-th training font) of its left
and right side bearings, in cap heights (the ink height of H). Written fonts space their
glyphs with these (glyph2vec.outlines.fit.glyph_outline).
"""

import json
import sys
from pathlib import Path

import numpy as np
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont

from glyph2vec.fonts.read import h_height

ALNUM = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
folder, every = Path(sys.argv[1]), int(sys.argv[2]) if len(sys.argv) > 2 else 4
paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".ttf", ".otf"))[::every]
lsb, rsb = {c: [] for c in ALNUM}, {c: [] for c in ALNUM}
used = 0
for p in paths:
    try:
        f = TTFont(str(p), lazy=True)
        cmap, gs = f.getBestCmap(), f.getGlyphSet()
        if not all(ord(c) in cmap for c in ALNUM):
            continue
        cap = h_height(f)
        rows = {}
        for c in ALNUM:
            g = gs[cmap[ord(c)]]
            bp = BoundsPen(gs)
            g.draw(bp)
            if bp.bounds is None:
                raise ValueError
            rows[c] = (bp.bounds[0] / cap, (g.width - bp.bounds[2]) / cap)
    except Exception:  # noqa: BLE001 - a font we cannot measure is left out
        continue
    used += 1
    for c, (a, b) in rows.items():
        lsb[c].append(a)
        rsb[c].append(b)
doc_path = Path("glyph2vec/char_metrics.json")
doc = json.loads(doc_path.read_text(encoding="utf-8"))
for c in set(ALNUM):
    doc["chars"][c]["lsb"] = round(float(np.median(lsb[c])), 4)
    doc["chars"][c]["rsb"] = round(float(np.median(rsb[c])), 4)
doc["spacing_source"] = f"side bearings: medians over {used} training fonts (every {every}th), in cap heights"
doc_path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
print(used, {c: (doc["chars"][c]["lsb"], doc["chars"][c]["rsb"]) for c in "AHOVano1"})
