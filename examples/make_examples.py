"""Regenerate the example files (needs the corpus in ../shared/fonts; not used by the tests).

    python examples/make_examples.py
"""

from pathlib import Path

from PIL import Image

from glyph2vec.curves import Curves, example_shapes, save_curves
from glyph2vec.dataset import DEFAULT_CHARS
from glyph2vec.fontio import open_fonts, render_font

HERE = Path(__file__).parent
ABEEZEE = HERE.parent.parent / "shared" / "fonts" / "train" / "gf-abeezee-400-normal.ttf"

save_curves(Curves(example_shapes()), HERE / "shapes.json")
glyphs = render_font(open_fonts(ABEEZEE)[0], DEFAULT_CHARS, 64)
for ch, img in zip(DEFAULT_CHARS, glyphs.images):
    Image.fromarray(img, mode="L").save(HERE / "abeezee" / f"{ch}.png")
