"""Write glyph2vec/char_metrics.json: where each character's ink sits in the dataset convention.

    python tools/char_metrics.py data/train62.npz

For every character, the median over the training fonts of the ink's top and bottom and of its
width, in cap heights above the baseline (bottom < 0 for descenders), and the median side
bearings of the true fonts are not here (see glyph2vec.outlines.fit). Used to place a reference image
of a known letter (image normalisation) the way fonts place that letter.
"""

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from glyph2vec.shapes.convention import DEFAULT  # noqa: E402
from glyph2vec.learning.dataset import load_dataset  # noqa: E402

ds = load_dataset(Path(sys.argv[1]))
c = DEFAULT
px = c.canvas / 2.0  # pixels per field unit
cap_px = c.cap_height * px
base_row = (c.baseline_y + 1.0) * px
out = {}
for j, ch in enumerate(ds.chars):
    ink = ds.images[:, j] < 128  # (F, S, S)
    rows = ink.any(axis=2)
    cols = ink.any(axis=1)
    ok = rows.any(axis=1)
    top = np.argmax(rows[ok], axis=1)
    bottom = rows.shape[1] - np.argmax(rows[ok][:, ::-1], axis=1)
    left = np.argmax(cols[ok], axis=1)
    right = cols.shape[1] - np.argmax(cols[ok][:, ::-1], axis=1)
    out[ch] = {"top": round(float(np.median((base_row - top) / cap_px)), 4),
               "bottom": round(float(np.median((base_row - bottom) / cap_px)), 4),
               "width": round(float(np.median((right - left) / cap_px)), 4)}
doc = {"source": f"{Path(sys.argv[1]).name}: medians over {len(ds)} training fonts, in cap heights",
       "chars": out}
Path("glyph2vec/char_metrics.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
print(json.dumps({k: out[k] for k in "AQgjxbf0"}))
