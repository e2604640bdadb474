"""A variable font's instances beside the static fonts of the same weights, as a type designer reads
them: wiggle, structure (zone misses, semi-upright lines per glyph, stem CV: ``benchmarks.structure``),
topology glyph by glyph, and a line of each set at 200 px.

    python tools/variable_structure.py [REF.png] [--out sheet.png]

runs ``style-transfer REF --weights 300,400,700`` with and without ``--variable`` (the README's reference
by default) and prints a row per weight and source."""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

WEIGHTS = (300, 700)
TEXT = "Hamburg Rag 0123 aegs"


def main() -> None:
    from fontTools.ttLib import TTFont
    from fontTools.varLib.instancer import instantiateVariableFont
    from PIL import Image

    from benchmarks.structure import font_measures as measures
    from benchmarks.drawings import save_stacked
    from benchmarks.family import set_line

    ap = argparse.ArgumentParser()
    ap.add_argument("ref", nargs="?", default="examples/reference/R.png")
    ap.add_argument("--out", type=Path, default=Path("variable-structure-200px.png"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for extra, out in (([], d / "static"), (["--variable"], d / "var")):
            subprocess.run([sys.executable, "-m", "glyph2vec", "style-transfer", a.ref, "-o", str(out), "--weights",
                            "300,400,700", *extra], check=True, capture_output=True)
        vf = next((d / "var").glob("*-VF.ttf"))
        for w in WEIGHTS:
            inst = d / f"inst{w}.ttf"
            instantiateVariableFont(TTFont(str(vf)), {"wght": w}).save(str(inst))
            static = next(p for p in (d / "static").glob("*.ttf") if TTFont(str(p))["OS/2"].usWeightClass == w)
            (ms, ts), (mi, ti) = measures(static), measures(inst)
            for label, m in (("static font", ms), ("variable instance", mi)):
                print(f"{w} {label}: wiggle {m['wiggle']:.4f}, zone misses {m['zone']:.3f}, semi-upright lines a "
                      f"glyph {m['semi']:.3f}, stem CV {m['stem']:.4f}")
            print(f"{w} glyphs with the static font's pieces and counters: {sum(ti.get(c) == ts[c] for c in ts)} "
                  f"of {len(ts)}")
            rows += [Image.fromarray(set_line(TTFont(str(p)), TEXT, 200)) for p in (static, inst)]
    save_stacked(rows, a.out, gap=10)
    print(f"wrote {a.out}: static and instance, {', '.join(map(str, WEIGHTS))}, top to bottom")


if __name__ == "__main__":
    main()
