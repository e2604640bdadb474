"""Add where the punctuation and symbols of printable ASCII sit in the training fonts to
glyph2vec/char_metrics.json (key ``marks``).

    python tools/mark_metrics.py ../shared/fonts/train [every]

For each printable ASCII character that is no letter or digit: the median over the fonts (every
``every``-th training font that has it) of its ink's top and bottom above the baseline, its ink width and
its side bearings, in cap heights (the ink height of H). A cropped image of a mark is placed by these (a
quote at the cap height, a comma under the line: glyph2vec.images.normalize), and a written mark spaced
by them (glyph2vec.outlines.fit.side_bearings). Letters and digits stay the only characters that tell a
folder's scale and baseline (``chars``): the marks' sizes differ too much from face to face.
"""

import json
import sys
from pathlib import Path

import numpy as np
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from glyph2vec.charsets import PRINTABLE_MARKS  # noqa: E402
from glyph2vec.fonts.read import h_height  # noqa: E402

folder, every = Path(sys.argv[1]), int(sys.argv[2]) if len(sys.argv) > 2 else 4
paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".ttf", ".otf"))[::every]
rows = {c: [] for c in PRINTABLE_MARKS}
used = 0
for p in paths:
    try:
        f = TTFont(str(p), lazy=True)
        cmap, gs = f.getBestCmap() or {}, f.getGlyphSet()
        cap = h_height(f)
        if not cap:
            continue
        for c in PRINTABLE_MARKS:
            if ord(c) not in cmap:
                continue
            g = gs[cmap[ord(c)]]
            bp = BoundsPen(gs)
            g.draw(bp)
            if bp.bounds is None:
                continue
            x0, y0, x1, y1 = bp.bounds
            rows[c].append((y1 / cap, y0 / cap, (x1 - x0) / cap, x0 / cap, (g.width - x1) / cap))
    except Exception:  # noqa: BLE001 - a font we cannot measure is left out
        continue
    used += 1
doc_path = Path("glyph2vec/char_metrics.json")
doc = json.loads(doc_path.read_text(encoding="utf-8"))
doc["marks"] = {c: dict(zip(("top", "bottom", "width", "lsb", "rsb"),
                            (round(float(v), 4) for v in np.median(np.array(r), axis=0))), fonts=len(r))
                for c, r in rows.items() if r}
doc["marks_source"] = (f"marks: medians over the training fonts that have each (of {used}, every {every}th), "
                       "from their outlines, in cap heights")
doc_path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
print(used, {c: (m["bottom"], m["top"]) for c, m in doc["marks"].items()})
