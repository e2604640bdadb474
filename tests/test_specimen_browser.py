"""The HTML specimen in a real headless Chromium: the page sets the font it embeds, as the PNG does."""

import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from glyph2vec.shapes.curves import Curves, example_shapes
from glyph2vec.jobs.export import export
from glyph2vec.fonts.specimen import ALPHABET_PX, specimen_html, specimen_image

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed: apt-get install chromium (.ci/run installs it)")
#: Darker than this is glyph ink (the size labels are grey, 128-136).
INK = 100


def _screenshot(html, out, tmp_path):
    r = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                        "--force-device-scale-factor=1", "--window-size=2400,1400", f"--screenshot={out}",
                        f"--user-data-dir={tmp_path / 'profile'}", html.as_uri()],
                       capture_output=True, text=True, timeout=120)
    assert out.exists(), r.stderr[-2000:]
    return np.asarray(Image.open(out).convert("L"))


def _first_line(gray):
    """(height, left, right, ink area) of the first band of glyph ink."""
    rows = (gray < INK).any(axis=1)
    top = int(np.argmax(rows))
    bottom = top + int(np.argmax(~rows[top:]))
    band = gray[top:bottom] < INK
    cols = np.nonzero(band.any(axis=0))[0]
    return bottom - top, int(cols[0]), int(cols[-1]), int(band.sum())


def test_html_specimen_sets_the_font_like_the_png(tmp_path):
    font = tmp_path / "f.ttf"
    export(Curves(example_shapes()), font)
    html = tmp_path / "s.html"
    specimen_html(font, html)
    shot = _screenshot(html, tmp_path / "shot.png", tmp_path)
    png = specimen_image(font)
    h1, l1, r1, a1 = _first_line(shot)
    h2, l2, r2, a2 = _first_line(png)
    # the first line (the alphabet at ALPHABET_PX) has the same glyphs, advances and kerning in both
    assert abs((r1 - l1) - (r2 - l2)) <= 3 and abs(h1 - h2) <= 3
    assert abs(a1 - a2) <= 0.03 * a2
    assert h2 >= 0.6 * ALPHABET_PX * 0.7  # capitals of a 700/1000 cap height at 64 px
    # the comparison can fail: the same page with the font's name broken falls back to another font
    broken = tmp_path / "broken.html"
    broken.write_text(html.read_text().replace("font-family:'G2VSpecimen'", "font-family:'NoSuchFont'"))
    h3, l3, r3, a3 = _first_line(_screenshot(broken, tmp_path / "broken.png", tmp_path))
    assert abs((r3 - l3) - (r2 - l2)) > 3 or abs(a3 - a2) > 0.03 * a2
