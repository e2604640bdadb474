"""Fonts written with the reference's corners beside the same fonts with the model's corners and the true
font, as a type designer reads them: wiggle, structure (zone misses, semi-upright lines per glyph, stem CV:
``benchmarks.structure``), sharp turns, and pieces and counters glyph by glyph against the true font; and
a line of each set at 200 px.

    python tools/corner_structure.py [--out sheet.png]

draws each face's reference letter at a cap height of 200 px (as a user gives one) from the val fonts of
``FACES`` (needs ../shared/fonts), runs ``style-transfer`` on it with the corners read and with
``--corner-radius 0``, and prints a row per font."""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

#: (val font, reference letter): the generated-outline bench's round-ended faces and its pixel face.
FACES = (("deb-comic-neue-regular.otf", "C"), ("deb-latin-modern-sans-demi-cond-10-oblique.otf", "U"),
         ("deb-induni-c-bold-italic.otf", "H"), ("deb-8-bit-limit-brk-regular.ttf", "K"))
TEXT = "Hamburg Rag 0123 aegs"


def main() -> None:
    from fontTools.ttLib import TTFont
    from PIL import Image

    from benchmarks.structure import font_measures as measures
    from benchmarks.drawings import _drawn, save_stacked
    from benchmarks.family import set_line

    ap = argparse.ArgumentParser()
    ap.add_argument("--fonts", type=Path, default=Path("../shared/fonts/val"))
    ap.add_argument("--out", type=Path, default=Path("corner-structure-200px.png"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for name, char in FACES:
            true = a.fonts / name
            ref = d / f"{char}.png"
            Image.fromarray(np.uint8(_drawn(str(true), char, 200) * 255)).save(ref)
            written = {}
            for label, extra in (("corners read", []), ("model's corners", ["--corner-radius", "0"])):
                out = d / f"{Path(name).stem}-{len(written)}.ttf"
                r = subprocess.run([sys.executable, "-m", "glyph2vec", "-v", "style-transfer", str(ref), "-o", str(out),
                                    *extra], check=True, capture_output=True, text=True)
                read = next((line for line in r.stderr.splitlines() if "corners:" in line), "square")
                written[label] = (out, read)
            mt, tt = measures(true)
            print(f"{name} ({char}), true font: wiggle {mt['wiggle']:.4f}, sharp turns {mt['sharp']:.1f}, zone misses "
                  f"{mt['zone']:.3f}, semi-upright lines a glyph {mt['semi']:.3f}, stem CV {mt['stem']:.4f}")
            for label, (out, read) in written.items():
                m, t = measures(out)
                print(f"  {label} ({read.split('corners: ')[-1]}): wiggle {m['wiggle']:.4f}, sharp turns "
                      f"{m['sharp']:.1f}, zone misses {m['zone']:.3f}, semi-upright lines a glyph {m['semi']:.3f}, "
                      f"stem CV {m['stem']:.4f}; glyphs with the true font's pieces and counters "
                      f"{sum(t.get(c) == tt[c] for c in tt)} of {len(tt)}")
            rows += [Image.fromarray(set_line(TTFont(str(p)), TEXT, 200))
                     for p in (true, written["model's corners"][0], written["corners read"][0])]
    save_stacked(rows, a.out, gap=10)
    print(f"wrote {a.out}: per face the true font, the model's corners, the corners read, top to bottom")


if __name__ == "__main__":
    main()
