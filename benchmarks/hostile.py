"""Hostile inputs: the memory and time of the worst input each bound of ``glyph2vec.limits`` accepts,
each a whole process (its peak resident memory), beside ``python -c "import torch"`` in the same run."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from glyph2vec import limits

ROOT = Path(__file__).parent.parent
#: What a worst accepted input may take, the issue's bound (GB of resident memory).
MEMORY_BOUND_GB = 2.0
#: Glyphs of the widest accepted shape (MAX_PRIMITIVES x MAX_CURVES) in the curves file exported.
WIDE_GLYPHS = 8

_PEAK = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
         "r = subprocess.run(sys.argv[1:], capture_output=True); "
         "print(r.returncode, time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")


def _peak(args: list[str], cwd: Path) -> tuple[int, float, float]:
    """(exit status, seconds, peak resident memory of the largest process, GB) of a command."""
    out = subprocess.run([sys.executable, "-c", _PEAK, *args], capture_output=True, text=True, cwd=cwd).stdout.split()
    rc, seconds, kb = int(out[0]), float(out[1]), float(out[2])
    return rc, seconds, kb / 1e6  # ru_maxrss is in KB on Linux


def _wide_curves(path: Path) -> None:
    """A curves file of WIDE_GLYPHS glyphs, each MAX_PRIMITIVES shapes of MAX_CURVES curves: discs and
    rings scattered over the canvas (each shape a disc cut by its other curves)."""
    rng = np.random.default_rng(0)
    v, p = limits.MAX_PRIMITIVES, limits.MAX_CURVES
    glyphs = {}
    for g in range(WIDE_GLYPHS):
        P = np.zeros((v, p, 6))
        for i in range(v):
            cx, cy, r = rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.4), rng.uniform(0.05, 0.2)
            P[i, :] = [1, 0, 1, -2 * cx, -2 * cy, cx * cx + cy * cy - r * r]
            for j in range(1, p):  # half-planes through the disc: pieces of it
                a = rng.uniform(0, 2 * np.pi)
                P[i, j] = [0, 0, 0, np.cos(a), np.sin(a), -(np.cos(a) * cx + np.sin(a) * cy) - r * 0.9]
        glyphs[chr(ord("A") + g)] = np.round(P, 6).tolist()
    doc = {"format": "glyph2vec-curves", "format_version": 1, "v": v, "p": p,
           "features": ["x^2", "xy", "y^2", "x", "y", "1"], "convention": {"version": 1}, "glyphs": glyphs}
    path.write_text(json.dumps(doc))


def _dense_ufo(path: Path) -> None:
    """A UFO of one glyph with MAX_POINTS points (a fine zigzag round a box)."""
    import ufoLib2

    font = ufoLib2.Font()
    g = font.newGlyph("A")
    g.unicodes, g.width = [0x41], 700
    pen = g.getPen()
    n = limits.MAX_POINTS
    for k in range(n):
        t = 2 * np.pi * k / n
        r = 300 + (8 if k % 2 else 0)
        pt = (float(350 + r * np.cos(t)), float(350 + r * np.sin(-t)))
        (pen.moveTo if k == 0 else pen.lineTo)(pt)
    pen.closePath()
    font.save(path)


def _big_page(path: Path) -> None:
    """A page of MAX_INPUT_PIXELS pixels (a square) with one letter on it."""
    from PIL import Image

    side = int(limits.MAX_INPUT_PIXELS ** 0.5)
    page = Image.new("L", (side, side), 255)
    letter = Image.open(ROOT / "examples" / "abeezee" / "R.png").convert("L")
    page.paste(letter.resize((letter.width * 4, letter.height * 4)), (side // 3, side // 3))
    page.save(path)


def bench_hostile(lines: list[str]) -> None:
    t0 = time.time()
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        torch_s = min(_peak([sys.executable, "-c", "import torch"], d)[1] for _ in range(3))
        _wide_curves(d / "wide.json")
        _dense_ufo(d / "dense.ufo")
        _big_page(d / "page.png")
        g2v = [sys.executable, "-m", "glyph2vec", "-q"]
        side, frames = limits.MAX_IMAGE_SIDE, limits.MAX_STRIP_PIXELS // (1000 * 1000)
        strip_side = int((limits.MAX_STRIP_PIXELS / limits.MAX_FRAMES) ** 0.5)
        cases = [
            (f"`render --size {side}` (`MAX_IMAGE_SIDE`)",
             g2v + ["render", str(ROOT / "examples" / "shapes.json"), "--char", "O", "--size", str(side), "-o",
                    str(d / "r.png")]),
            (f"`reconstruct --size {side}`",
             g2v + ["reconstruct", str(ROOT / "examples" / "abeezee" / "R.png"), "--size", str(side), "-o",
                    str(d / "rc.png")]),
            (f"`export` of {WIDE_GLYPHS} glyphs of {limits.MAX_PRIMITIVES} shapes x {limits.MAX_CURVES} curves "
             "(`MAX_PRIMITIVES`, `MAX_CURVES`)", g2v + ["export", str(d / "wide.json"), "-o", str(d / "wide.ttf")]),
            (f"`export` of a UFO glyph of {limits.MAX_POINTS:,} points (`MAX_POINTS`)",
             g2v + ["export", str(d / "dense.ufo"), "-o", str(d / "dense.ttf")]),
            (f"`interpolate --steps {frames} --size 1000` (`MAX_STRIP_PIXELS`)",
             g2v + ["interpolate", str(ROOT / "examples" / "abeezee" / "A.png"),
                    str(ROOT / "examples" / "abeezee" / "B.png"), "--steps", str(frames), "--size", "1000", "-o",
                    str(d / "strip.png")]),
            (f"`interpolate --steps {limits.MAX_FRAMES} --size {strip_side}` (`MAX_FRAMES`, `MAX_STRIP_PIXELS`)",
             g2v + ["interpolate", str(ROOT / "examples" / "abeezee" / "A.png"),
                    str(ROOT / "examples" / "abeezee" / "B.png"), "--steps", str(limits.MAX_FRAMES), "--size",
                    str(strip_side), "-o", str(d / "strip2.png")]),
            (f"`preprocess` of a page of {limits.MAX_INPUT_PIXELS / 1e6:.0f} million pixels (`MAX_INPUT_PIXELS`)",
             g2v + ["preprocess", str(d / "page.png"), "-o", str(d / "pp")]),
        ]
        rows = []
        for name, args in cases:
            rc, seconds, gb = _peak(args, d)
            rows.append(f"| {name} | {'ok' if rc == 0 else f'exit {rc}'} | {seconds:.1f} | {seconds / torch_s:.1f} | "
                        f"{gb:.2f} | {'yes' if gb < MEMORY_BOUND_GB else '**no**'} |")
    lines += ["## Hostile inputs", "",
              f"Measured by `make bench ONLY=hostile` (`benchmarks/hostile.py`, {time.time() - t0:.0f} s): the worst "
              "input each bound of `glyph2vec/limits.py` accepts, each run as a whole process; the "
              "memory is the peak resident memory of its largest process (`getrusage`), the time beside "
              f"`python -c \"import torch\"` in the same run ({torch_s:.2f} s). A larger input is refused in one line "
              "before any work (tests/test_hostile.py).", "",
              f"| worst accepted input | result | seconds | x `import torch` | peak memory, GB | under "
              f"{MEMORY_BOUND_GB:g} GB |", "|---|---|---|---|---|---|", *rows, ""]
