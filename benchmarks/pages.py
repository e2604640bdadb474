"""Filled templates for the bench, the tests' fixtures and the README's example: letters drawn into a
template's cells with a seeded jitter, then printed as a clean page, a flatbed scan or a phone photo."""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

import numpy as np

#: Jitter of each drawn letter: position (share of the cell), size (share), rotation (degrees).
JITTER_POSITION, JITTER_SIZE, JITTER_ROTATION = 0.10, 0.05, 3.0
#: Print resolution of the filled pages, dots per inch.
FILL_DPI = 300
#: Pen gray of the drawn letters (0 black).
PEN = 28


@dataclass(frozen=True)
class Drawn:
    """One letter drawn into a cell."""

    key: str
    bottom: float  # its ink's bottom, cap heights above the cell's printed baseline
    box: tuple  # its ink box on the page, mm (y0, y1, x0, x1)
    image: np.ndarray  # the letter alone, as drawn (gray uint8, paper 255), for a folder


def _letter(font, text: str, px: float, rotation: float) -> tuple[np.ndarray, float, float]:
    """``text`` set at ``px`` per em, turned ``rotation`` degrees about its baseline's middle ->
    (gray tile, the tile's point of that middle (x, y))."""
    from PIL import Image, ImageDraw

    bbox = font.getbbox(text, anchor="ls")
    side = int(2.4 * max(bbox[2] - bbox[0], bbox[3] - bbox[1], 8)) + 8
    tile = Image.new("L", (side, side), 255)
    mid = (bbox[0] + bbox[2]) / 2
    ImageDraw.Draw(tile).text((side / 2 - mid, side / 2), text, font=font, fill=PEN, anchor="ls")
    tile = tile.rotate(rotation, resample=Image.BICUBIC, center=(side / 2, side / 2), fillcolor=255)
    return np.asarray(tile), side / 2, side / 2


def fill_page(layout, page, font_path: str, seed: int, keys=None, dpi: float = FILL_DPI):
    """Page ``page`` of a template printed at ``dpi`` with each cell's letter drawn from a font, at the
    cell's cap height and jittered (seeded): -> (gray uint8 page, [Drawn]). ``keys``: the cells to fill
    (default: all); a sample of a letter is drawn alike, its jitter apart."""
    from PIL import ImageFont

    from glyph2vec.charsets import key_text
    from glyph2vec.files import split_font_path
    from glyph2vec.images.template import MM_PER_INCH, page_image

    path, index = split_font_path(font_path)
    k = dpi / MM_PER_INCH
    im = np.asarray(page_image(layout, page, dpi)).copy()
    probe = ImageFont.truetype(str(path), 1000, index=index)
    hb = probe.getbbox("H", anchor="ls")
    em_per_cap = 1000 / max(1, hb[3] - hb[1])
    rng = np.random.default_rng(seed)
    drawn = []
    for cell in page.cells:
        if keys is not None and cell.key not in keys:
            continue
        text = key_text(cell.key)
        scale = 1 + rng.uniform(-JITTER_SIZE, JITTER_SIZE)
        rot = rng.uniform(-JITTER_ROTATION, JITTER_ROTATION)
        dx = rng.uniform(-JITTER_POSITION, JITTER_POSITION) * cell.width
        dy = rng.uniform(-JITTER_POSITION, JITTER_POSITION) * cell.height
        font = ImageFont.truetype(str(path), max(4, int(round(cell.cap * k * scale * em_per_cap))), index=index)
        tile, tx, ty = _letter(font, text, cell.cap * k * scale * em_per_cap, rot)
        cx, cy = (cell.x + cell.width / 2 + dx) * k, (cell.baseline + dy) * k
        x0, y0 = int(round(cx - tx)), int(round(cy - ty))
        h, w = tile.shape
        sub = im[max(0, y0):y0 + h, max(0, x0):x0 + w]
        t = tile[max(0, -y0):max(0, -y0) + sub.shape[0], max(0, -x0):max(0, -x0) + sub.shape[1]]
        im[max(0, y0):y0 + h, max(0, x0):x0 + w] = np.minimum(sub, t)
        rows = np.nonzero((tile < 128).any(axis=1))[0]
        cols = np.nonzero((tile < 128).any(axis=0))[0]
        bottom_px = y0 + rows.max() + 1 if rows.size else cy
        box = (y0 + rows.min(), y0 + rows.max() + 1, x0 + cols.min(), x0 + cols.max() + 1) if rows.size else (0, 0, 0, 0)
        drawn.append(Drawn(cell.key, (cell.baseline * k - bottom_px) / (cell.cap * k), tuple(v / k for v in box),
                           tile))
    return im, drawn


def _jpeg(a: np.ndarray, quality: int) -> np.ndarray:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.clip(a, 0, 255))).save(buf, format="JPEG", quality=quality)
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("L"))


def flatbed_scan(a: np.ndarray, seed: int) -> np.ndarray:
    """A flatbed scan: the page a little askew (0.8 degrees), soft, on slightly grey paper, noise, JPEG q85."""
    from PIL import Image, ImageFilter

    rng = np.random.default_rng(seed)
    im = Image.fromarray(a).rotate(0.8, resample=Image.BICUBIC, expand=True, fillcolor=255)
    im = im.filter(ImageFilter.GaussianBlur(0.8))
    g = 20 + np.asarray(im, np.float32) * (238 - 20) / 255 + rng.normal(0, 4, im.size[::-1])
    return _jpeg(g, 85)


def phone_photo(a: np.ndarray, seed: int, tilt: float = 15.0, long_side: int = 2400) -> np.ndarray:
    """A phone photo: the page tilted ``tilt`` degrees away from the camera (perspective) and turned 2
    degrees, on a darker table, lit unevenly, soft, with noise, JPEG q70, ``long_side`` pixels high."""
    from scipy.ndimage import map_coordinates

    from glyph2vec.images.scan import homography, project

    rng = np.random.default_rng(seed)
    h, w = a.shape
    # the page's corners through a pinhole camera, the page turned about its horizontal middle
    t, f = math.radians(tilt), 2.2 * h
    corners = []
    for x, y in [(0, 0), (w, 0), (w, h), (0, h)]:
        X, Y = x - w / 2, y - h / 2
        Yc, Zc = Y * math.cos(t), f + Y * math.sin(t)
        corners.append((X * f / Zc, Yc * f / Zc))
    c = np.asarray(corners)
    r = math.radians(2.0)
    c = c @ np.array([[math.cos(r), math.sin(r)], [-math.sin(r), math.cos(r)]])
    c -= c.min(axis=0)
    k = float(long_side / (c[:, 1].max() * 1.12))
    c = c * k + np.array([0.06, 0.06]) * long_side
    W, H = int(c[:, 0].max() + 0.06 * long_side), long_side
    Hm = homography(c, np.array([(0, 0), (w, 0), (w, h), (0, h)], float))  # photo -> page
    yy, xx = np.mgrid[0:H, 0:W].astype(np.float64)
    px, py = project(Hm, xx + 0.5, yy + 0.5)
    inside = (px >= 0) & (px < w) & (py >= 0) & (py < h)
    # the page is sampled from a softened copy (the photo has fewer pixels than the print)
    from PIL import Image, ImageFilter

    soft = np.asarray(Image.fromarray(a).filter(ImageFilter.GaussianBlur(0.5 / k)), np.float32)
    page = map_coordinates(soft, [py - 0.5, px - 0.5], order=1, cval=255)
    light = 0.62 + 0.38 * (0.5 + 0.5 * np.cos((xx / W - rng.uniform(0.2, 0.8)) * 2.2)
                           * np.cos((yy / H - rng.uniform(0.2, 0.8)) * 1.6))
    g = np.where(inside, 25 + page * (235 - 25) / 255, 70.0) * light + rng.normal(0, 5, (H, W))
    return _jpeg(g, 70)
