"""The back end on the analytic shapes of examples/shapes.json: accuracy, speed, memory."""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


PEAK_MEMORY_SNIPPET = """
import sys
from glyph2vec.shapes import raster
from glyph2vec.shapes.curves import example_shapes

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1])

P = example_shapes()["O"]
raster.render(P, 64)
open("/proc/self/clear_refs", "w").write("5")  # reset the peak (VmHWM) to the current RSS
base = status("VmRSS")
raster.render(P, int(sys.argv[1]))
print(base, status("VmHWM"))
"""


def _best_of(fn, n=3):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def bench_backend(lines: list[str]) -> None:
    from fontTools.ttLib import TTFont

    from glyph2vec.shapes import raster
    from glyph2vec.shapes.curves import Curves, example_shapes
    from glyph2vec.outlines.coverage import font_coverage
    from glyph2vec.outlines.fit import glyph_outline
    from glyph2vec.jobs.export import export

    shapes = example_shapes()
    lines += ["## Back end (analytic shapes of `examples/shapes.json`)", "",
              "Command: `python -m benchmarks.run` (this section: `bench_backend`).", "",
              "| measure | value |", "|---|---|"]
    for size in (512, 2048, 4096):
        t = _best_of(lambda: raster.render(shapes["O"], size), 3 if size < 4096 else 1)
        lines.append(f"| render one glyph (ring O) at {size}×{size}, anti-aliased | {t:.2f} s |")
    out = subprocess.run([sys.executable, "-c", PEAK_MEMORY_SNIPPET, "4096"], capture_output=True, text=True,
                         check=True).stdout.split()
    base, peak = int(out[0]) / 1024, int(out[1]) / 1024
    lines.append(f"| peak resident memory rendering 4096×4096 | {peak:.0f} MiB for the process, "
                 f"{peak - base:.0f} MiB above it after imports (torch) |")
    times = []
    glyph_outline(shapes["O"])  # warm-up (first torch and scipy calls)
    for ch, P in shapes.items():
        times.append(_best_of(lambda: glyph_outline(P, char=ch), 3))
    lines.append(f"| contour + fit + overlap removal per glyph (grid of pitch 2/512 over the ink) | "
                 f"{1000 * np.mean(times):.0f} ms mean, {1000 * max(times):.0f} ms max |")
    from glyph2vec.shapes.convention import DEFAULT as c
    from dataclasses import replace

    from glyph2vec.outlines.policy import FOLLOWED, OutlineSettings

    for label, settings in (("precise settings (`outline.FOLLOWED`, as an outline that follows an image)",
                             OutlineSettings(**FOLLOWED)),
                            ("a model's curves' defaults (`outline.CURVES`: seams below a canvas pixel smoothed "
                             "away, fitted within 20 units)", OutlineSettings())):
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "s.ttf"
            # the back end alone: the tidy step changes a font's shapes on purpose (these unrelated shapes
            # would be brought to one stem), and is measured in "Typeface structure"
            export(Curves(shapes), path, settings=replace(settings, tidy=None))
            font = TTFont(str(path))
            ious, pts = [], []
            for ch, P in shapes.items():
                o = glyph_outline(P, settings=settings, char=ch)  # spaced as the font spaces it
                s = c.units_per_field
                win = (o.x_shift - s, s * (c.baseline_y - 1), o.x_shift + s, s * (c.baseline_y + 1))
                a = font_coverage(path, ch, 512, win) > 0.5
                b = raster.coverage(P, 512) > 0.5
                ious.append((ch, float((a & b).sum() / (a | b).sum())))
                g = font["glyf"][font.getBestCmap()[ord(ch)]]
                coords, _, flags = g.getCoordinates(font["glyf"])
                on = int(sum(f & 1 for f in flags))
                pts.append((ch, on, len(flags) - on))
        lines.append(f"| IoU of the exported TTF (FreeType, 512²) vs the exact field, {label} | "
                     + ", ".join(f"{ch} {v:.4f}" for ch, v in ious) + " |")
        lines.append(f"| on-curve / off-curve points per glyph (TTF), {label} | "
                     + ", ".join(f"{ch} {a}/{b}" for ch, a, b in pts) + " |")
    lines.append("")
