"""Regenerate the example files (needs the corpus in ../shared/fonts; not used by the tests).

    python examples/make_examples.py
"""

from pathlib import Path

from PIL import Image

from glyph2vec.shapes.curves import Curves, example_shapes, save_curves
from glyph2vec.learning.dataset import DEFAULT_CHARS
from glyph2vec.fonts.read import open_fonts, render_font

HERE = Path(__file__).parent
ABEEZEE = HERE.parent.parent / "shared" / "fonts" / "train" / "gf-abeezee-400-normal.ttf"

save_curves(Curves(example_shapes()), HERE / "shapes.json")
glyphs = render_font(open_fonts(ABEEZEE)[0], DEFAULT_CHARS, 64)
for ch, img in zip(DEFAULT_CHARS, glyphs.images):
    Image.fromarray(img, mode="L").save(HERE / "abeezee" / f"{ch}.png")

# a sheet of letters as a user photographs one: ABeeZee set on one page, scanned and turned 1.5 degrees
import sys  # noqa: E402

sys.path.insert(0, str(HERE.parent))
from benchmarks.sheets import _rotate, _scan, render_sheet  # noqa: E402

page = _rotate(_scan(render_sheet(str(ABEEZEE), cap=90)[0], 0), 1.5)
(HERE / "sheet").mkdir(exist_ok=True)
Image.fromarray(page, mode="L").save(HERE / "sheet" / "abeezee-sheet.jpg", quality=80)
