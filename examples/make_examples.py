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

# a good reference for the README's main command: one letter cropped from a specimen set at 200 px
# (dark on light, some paper around it; any size works), and what the main command makes of it
from PIL import ImageDraw, ImageFont  # noqa: E402


def make_reference(out: Path = HERE / "reference") -> Path:
    out.mkdir(exist_ok=True)
    page = Image.new("L", (900, 320), 246)  # a specimen's off-white paper
    ImageDraw.Draw(page).text((40, 40), "Rag", font=ImageFont.truetype(str(ABEEZEE), 200), fill=24)
    page.crop((30, 45, 172, 270)).save(out / "R.png")
    return out / "R.png"


make_reference()
