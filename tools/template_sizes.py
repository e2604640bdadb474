"""Whether a filled template keeps its letters' written size: the README's example (every cell of
``glyph2vec template --samples 2 --ligatures "fi fl ff th"`` written in Architects Daughter with the
bench's jitter, photographed at 15 degrees: examples/make_examples.py), read back by ``vectorize``; for each
of ``g j p q y`` (and their second samples) the height of its glyph in the font over the height it was
written at (both in cap heights), and the warnings the reading gave.

    python tools/template_sizes.py [--geometry 2] [--font ../shared/fonts/train/gf-architects-daughter-400-normal.ttf]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.pages import fill_page, phone_photo  # noqa: E402
from glyph2vec.images.template import TemplateSpec, layout  # noqa: E402

LETTERS = "gjpqy"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--geometry", type=int, default=None, help="the template's geometry (default: the current)")
    ap.add_argument("--font", type=Path,
                    default=ROOT.parent / "shared" / "fonts" / "train" / "gf-architects-daughter-400-normal.ttf")
    a = ap.parse_args()
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    spec = TemplateSpec(samples=2, ligatures="fi fl ff th")
    if a.geometry is not None:
        spec = TemplateSpec(samples=2, ligatures="fi fl ff th", geometry=a.geometry)
    lay = layout(spec)
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        pages, written = [], {}
        for page in lay.pages:
            filled, drawn = fill_page(lay, page, str(a.font), seed=100 + page.number)
            cap = {c.key: c.cap for c in page.cells}
            written.update({x.key: (x.box[1] - x.box[0]) / cap[x.key] for x in drawn})
            pages.append(d / f"page-{page.number + 1}.jpg")
            Image.fromarray(phone_photo(filled, seed=100 + page.number, long_side=1800), mode="L").save(
                pages[-1], quality=80)
        r = subprocess.run([sys.executable, "-m", "glyph2vec", "vectorize", *map(str, pages), "-o", str(d / "svgs"),
                            "--font", str(d / "hand.ttf")], capture_output=True, text=True)
        warnings = [line for line in r.stderr.splitlines() if "warning" in line.lower()]
        font = TTFont(str(d / "hand.ttf"))
        gs, cmap = font.getGlyphSet(), font.getBestCmap()
        cap_units = 700.0

        def height(name):
            pen = BoundsPen(gs)
            gs[name].draw(pen)
            return (pen.bounds[3] - pen.bounds[1]) / cap_units

        order = font.getGlyphOrder()
        print(f"geometry {spec.geometry}: {len(lay.pages)} pages; {len(warnings)} warnings"
              + "".join(f"\n  {w}" for w in warnings))
        for ch in LETTERS:
            for key, name in ((ch, cmap[ord(ch)]), (f"{ch} 1", f"{cmap[ord(ch)]}.alt1")):
                if name in order and key in written:
                    print(f"  {key!r}: {height(name) / written[key]:.1%} of its written height "
                          f"({height(name):.3f} / {written[key]:.3f} cap heights)")


if __name__ == "__main__":
    main()
