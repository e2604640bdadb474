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

# a filled handwriting template, as a phone photographs it: `glyph2vec template --samples 2 --ligatures
# "fi fl ff th"` with every cell written in Architects Daughter (a handwriting face, OFL) with the bench's
# jitter, each page photographed at 15 degrees (benchmarks/pages.py); then the font it makes, set at 100 px
import subprocess  # noqa: E402

from benchmarks.pages import fill_page, phone_photo  # noqa: E402
from glyph2vec.images.template import TemplateSpec, layout  # noqa: E402

HAND = HERE.parent.parent / "shared" / "fonts" / "train" / "gf-architects-daughter-400-normal.ttf"
TEMPLATE = HERE / "template"
TEMPLATE.mkdir(exist_ok=True)
lay = layout(TemplateSpec(samples=2, ligatures="fi fl ff th"))
pages = []
for page in lay.pages:
    filled, _ = fill_page(lay, page, str(HAND), seed=100 + page.number)
    pages.append(TEMPLATE / f"page-{page.number + 1}.jpg")
    Image.fromarray(phone_photo(filled, seed=100 + page.number, long_side=1800), mode="L").save(pages[-1], quality=80)
run = [sys.executable, "-m", "glyph2vec"]
subprocess.run(run + ["vectorize", *map(str, pages), "-o", "/tmp/glyph2vec-hand", "--font", "/tmp/hand.ttf",
                      "--family", "My Hand", "--force"], check=True)


def set_line(font_path, lines, out, px=100):
    """Lines of text set in a font at ``px`` (HarfBuzz shaping through Pillow's raqm layout: calt, liga)."""
    font = ImageFont.truetype(str(font_path), px, layout_engine=ImageFont.Layout.RAQM)
    im = Image.new("L", (1900, int(px * 1.35) * len(lines) + px // 2), 255)  # room for the last line's descenders
    d = ImageDraw.Draw(im)
    for k, text in enumerate(lines):
        d.text((px // 3, px // 6 + k * int(px * 1.35)), text, font=font, fill=0)
    im.save(out)


set_line("/tmp/hand.ttf", ["banana little fine", "Handwriting Template 2026"], TEMPLATE / "hand-100px.png")
