"""Choose the kerning defaults on training fonts' own outlines (development only).

For a seeded sample of training fonts that kern: their adjustments of the kerning pairs
(uharfbuzz) against what :func:`glyph2vec.fonts.kerning.kern_pairs` gives from their outlines and
advances, over a grid of settings; prints the mean absolute errors (written font units).

    python tools/kern_tune.py data/train62.npz --fonts 120
"""

import argparse
import itertools
import random
from dataclasses import replace

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the benchmarks beside the package

from glyph2vec.learning.dataset import load_dataset  # noqa: E402
from benchmarks.measures import kerning_error, true_kerning, true_profiles  # noqa: E402
from glyph2vec.fonts.kerning import CAPITAL_PAIRS, CONTROL_PAIRS, LOWERCASE_PAIRS, MIXED_PAIRS, KernSettings, kern_pairs

ap = argparse.ArgumentParser()
ap.add_argument("data")
ap.add_argument("--fonts", type=int, default=120)
args = ap.parse_args()
ds = load_dataset(args.data)
pairs = list(CAPITAL_PAIRS + LOWERCASE_PAIRS + MIXED_PAIRS)
paths = list(ds.paths)
random.Random(0).shuffle(paths)
fonts = []
for path in paths:
    t = true_kerning(path, pairs + list(CONTROL_PAIRS))
    if not any(t[p] for p in CAPITAL_PAIRS):
        continue  # a font without kerning says nothing about kerning
    prof, k = true_profiles(path, ds.chars)
    fonts.append(({p: v * k for p, v in t.items()}, prof))
    if len(fonts) == args.fonts:
        break
print(f"{len(fonts)} kerned training fonts")
base = KernSettings()
grid = {"depth": [30.0, 50.0, 70.0, 100.0, 150.0], "strength": [0.4, 0.5, 0.6, 0.7, 0.8, 1.0],
        "min_kern": [10.0, 20.0, 30.0], "clearance": [-20.0, 10.0], "loosen": [False, True]}
for values in itertools.product(*grid.values()):
    s = replace(base, **dict(zip(grid, values)))
    ours = [kern_pairs(prof, s) for _, prof in fonts]
    trues = [t for t, _ in fonts]
    row = {name: kerning_error(trues, ours, list(group)) for name, group in
           (("caps", CAPITAL_PAIRS), ("lower", LOWERCASE_PAIRS), ("mixed", MIXED_PAIRS), ("control", CONTROL_PAIRS))}
    print(dict(zip(grid, values)), " ".join(f"{n} {r['ours']:.1f}/{r['none']:.1f}" for n, r in row.items()), flush=True)
