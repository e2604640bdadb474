"""Image normalisation: any glyph image -> a 64x64 glyph in the dataset convention.

Images are data, not layout: each step is a small pure function of arrays, and the last
one places the ink through the one :class:`~glyph2vec.shapes.convention.Convention`::

    read_image -> to_gray (alpha flattened on white) -> fix_polarity -> flatten_background
      -> ink_mask (specks removed) -> ink_box -> place

A set of images of one font (a folder, or several references) shares **one scale**,
measured from the letters whose size is known (``char_metrics.json``: where each character's
ink sits in the training fonts, in cap heights) -- never scaled glyph by glyph. Images of one
size whose letters agree on where the baseline runs share that frame (a template, an artboard):
each glyph keeps its own height above the one baseline (a bouncing or a descending letter stays
where it was drawn); otherwise each stands on the baseline by its own letter's known bottom.
An image of unknown letter is taken as a capital
standing on the baseline (cap height tall). An image already in the convention passes through
unchanged.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..shapes.convention import DEFAULT, Convention, char_metrics, glyph_metrics
from ..errors import InputError
from ..files import char_from_filename
from ..limits import MAX_INPUT_PIXELS

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tif", ".tiff", ".webp", ".svg")
#: Pixel value (0 ink .. 1 paper) below which a pixel counts as ink.
INK_THRESHOLD = 0.5
#: Side at which SVG input is rasterised.
SVG_RASTER_SIDE = 512
#: Ink components smaller than this share of the largest one are specks (scan noise) and removed.
SPECK_SHARE = 0.02
#: An image whose gray levels vary less than this is one flat tone (blank, or all ink).
UNIFORM_STD = 0.02
#: An image of nearly one tone still holds a mark (a small letter on a large page) when at least this
#: many pixels lie half the gray range away from its median tone (a letter of 20 px has hundreds).
LEAST_MARK_PIXELS = 64
#: Share of the image that, once inked, makes it "all ink" (nothing to trace).
ALL_INK_SHARE = 0.9
#: Components at least this share of the largest, side by side with no horizontal overlap, in an
#: ink box at least SEVERAL_GLYPHS_ASPECT times as wide as it is tall, mean several glyphs
#: (a stencil letter's pieces stand side by side too, but in a box of a letter's proportions).
SEVERAL_GLYPHS_SHARE = 0.25
SEVERAL_GLYPHS_ASPECT = 1.6
SEVERAL_GLYPHS_GAP = 0.15  # ... with a gap between them of at least this share of the ink height
#: Tolerance of "already in the convention": the set's scale within this ratio, placement within a pixel.
PASS_THROUGH_SCALE = 0.06
#: Letters of known size needed before a set's scale is trusted over a canvas-sized image's own placement
#: (one letter's height says little: x-heights run from 0.6 to 0.8 cap heights).
MIN_LETTERS_FOR_SCALE = 4
#: A set of canvas-sized images whose shared baseline (:func:`shared_baseline`) lies within this many
#: canvas pixels of the convention's is taken as in the convention (its letters may hang below the
#: line by design: a chain's beads 2 px below it were moved up 2 px before this rule).
CONVENTION_FRAME_SLACK = 3.0
#: Images of one size share a frame (a template, an artboard) when their letters' baselines, each
#: estimated from the letter's known bottom, agree within this share of the cap height (median
#: absolute deviation): then every glyph keeps its own height above that one baseline.
SHARED_FRAME_SPREAD = 0.08


# --------------------------------------------------------------------------- steps


def read_image(path: Path) -> np.ndarray:
    """Any supported image file -> float32 gray (H, W), paper = 1 (transparency flattened onto white).

    PNG, JPEG, BMP, TIFF, WebP, GIF (one frame; an animation is refused), turned upright by its EXIF
    orientation (a phone's photo), any mode (1-bit, gray, RGB, RGBA, palette,
    16-bit), and SVG (rasterised). Raises :class:`InputError` naming the file."""
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: a folder, not an image file")
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if path.suffix.lower() in (".svg", ".svgz"):
        return _read_svg(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                w, h = im.size
                if w * h > MAX_INPUT_PIXELS:
                    raise InputError(f"{path}: {w}x{h} pixels is too large an image "
                                     f"(at most {MAX_INPUT_PIXELS // 1_000_000} million pixels)")
                if w == 0 or h == 0:
                    raise InputError(f"{path}: the image is empty (0 pixels)")
                frames = getattr(im, "n_frames", 1)
                if frames > 1:
                    raise InputError(f"{path}: holds {frames} frames (an animation or several pages); "
                                     "save the one to read as a still image")
                im.load()
                return to_gray(_upright(im))
    except InputError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise InputError(f"{path}: too large an image (decompression bomb limit)") from None
    except UnidentifiedImageError:
        raise InputError(f"{path}: not a readable image (unknown format)") from None
    except (OSError, ValueError, SyntaxError, EOFError) as exc:
        raise InputError(f"{path}: not a readable image (truncated or corrupt: {exc})") from None


def _upright(im):
    """The image as it is meant to be seen: a photo's EXIF orientation (a phone held sideways) applied."""
    from PIL import ImageOps

    try:
        return ImageOps.exif_transpose(im)
    except (OSError, ValueError, SyntaxError):  # a broken EXIF block: the pixels as stored
        return im


def _read_svg(path: Path) -> np.ndarray:
    import io

    from PIL import Image

    try:
        import resvg_py
    except ImportError:
        raise InputError(f"{path}: SVG input needs resvg-py (pip install resvg-py)") from None
    try:
        png = bytes(resvg_py.svg_to_bytes(svg_path=str(path), background="#ffffff", width=SVG_RASTER_SIDE))
        with Image.open(io.BytesIO(png)) as im:
            im.load()
            return to_gray(im)
    except Exception as exc:  # noqa: BLE001 - resvg raises its own kinds for broken SVG
        raise InputError(f"{path}: not a readable SVG ({str(exc).splitlines()[0][:100] if str(exc) else type(exc).__name__})") from None


def to_gray(im) -> np.ndarray:
    """A PIL image of any mode -> float32 gray (H, W) in [0, 1], transparency flattened onto white."""
    from PIL import Image

    if im.mode in ("I;16", "I;16B", "I;16L", "I"):
        a = np.asarray(im, dtype=np.float64)
        top = 65535.0 if a.max() > 255 else 255.0
        return (np.clip(a / top, 0, 1)).astype(np.float32)
    if im.mode in ("RGBA", "LA", "PA") or (im.mode == "P" and "transparency" in im.info):
        bg = Image.new("RGBA", im.size, (255, 255, 255, 255))
        im = Image.alpha_composite(bg, im.convert("RGBA"))
    return np.asarray(im.convert("L"), dtype=np.float32) / 255.0


def _border(a: np.ndarray) -> np.ndarray:
    return np.concatenate([a[0], a[-1], a[:, 0], a[:, -1]])


def fix_polarity(a: np.ndarray) -> tuple[np.ndarray, bool]:
    """Light glyph on a dark ground -> dark on light. The ground is what the border mostly shows.
    Returns (image, whether it was inverted)."""
    if float(np.median(_border(a))) < 0.5:
        return 1.0 - a, True
    return a, False


#: The ground of an image is estimated on a copy at most about this many pixels on a side (it is smooth).
GROUND_SIDE = 128


def block_reduce(a: np.ndarray, f: int, op=np.maximum) -> np.ndarray:
    """``op`` (np.maximum or np.minimum) over each f x f block of an image (H, W) whose sides are multiples
    of ``f``: (H / f, W / f). Elementwise over the f^2 strided views (a reduction over a reshaped image's
    two block axes is 25x slower); the same values."""
    x = a.reshape(a.shape[0] // f, f, a.shape[1] // f, f)
    rows = x[:, 0]
    for i in range(1, f):
        rows = op(rows, x[:, i])
    out = rows[:, :, 0]
    for j in range(1, f):
        out = op(out, rows[:, :, j])
    return out


def ground_of(a: np.ndarray, side: int, sizes) -> np.ndarray:
    """The paper's level under an image (H, W), paper 1: a max filter removes the strokes, a blur smooths
    what is left; both on a copy reduced by block maxima to about ``side`` pixels (strokes cannot come
    back), then enlarged again. ``sizes(f, small_shape)``: (max filter side, blur radius) in the reduced
    copy's pixels, ``f`` its reduction."""
    from PIL import Image, ImageFilter
    from scipy.ndimage import maximum_filter

    h, w = a.shape
    f = max(1, max(h, w) // side)
    H, W = -(-h // f) * f, -(-w // f) * f
    small = block_reduce(np.pad(a, ((0, H - h), (0, W - w)), mode="edge"), f)
    k, blur = sizes(f, small.shape)
    # the max filter separable (scipy's; Pillow's MaxFilter is the same, edges repeated, in k^2 a pixel)
    im = Image.fromarray(maximum_filter(np.round(small * 255).astype(np.uint8), size=k, mode="nearest"))
    ground = im.filter(ImageFilter.GaussianBlur(blur))
    if f > 1:
        ground = ground.resize((W, H), Image.BILINEAR)
    return np.asarray(ground, dtype=np.float32)[:h, :w] / 255.0


def flatten_background(a: np.ndarray) -> np.ndarray:
    """Stretch the gray levels so the ground (border median) is white and the darkest ink black;
    an uneven ground (a scan's shading) is divided out by a heavily blurred copy of the image."""
    radius = max(a.shape) / 8.0
    g = np.maximum(ground_of(a, GROUND_SIDE, lambda f, _: (min(max(3, int(radius / f / 2) | 1), 61), radius / f)), 1e-3)
    b = np.clip(a / g, 0.0, 1.0)
    lo = float(np.percentile(b, 0.5))
    hi = float(np.median(_border(b)))
    if hi - lo < 0.05:
        return b
    if noise_level(b) > NOISY:  # a scan: its ink's own level, not its darkest noise, is black
        ink = b[b < (lo + hi) / 2]
        lo = float(np.median(ink)) if ink.size else lo
    return np.clip((b - lo) / (hi - lo), 0.0, 1.0).astype(np.float32)


def _components(mask: np.ndarray) -> np.ndarray:
    """8-connected components of a mask: labels 1..n, 0 = background (scipy.ndimage's ``label``)."""
    from scipy.ndimage import label

    return label(mask, structure=np.ones((3, 3), dtype=bool))[0]


def ink_mask(a: np.ndarray, threshold: float = INK_THRESHOLD) -> np.ndarray:
    """Pixels darker than ``threshold``, without specks (components under SPECK_SHARE of the largest)."""
    ink = a < threshold
    if not ink.any():
        return ink
    lab = _components(ink)
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    keep = sizes >= SPECK_SHARE * sizes.max()
    return keep[lab]


def glyph_count_problem(mask: np.ndarray) -> str | None:
    """'several glyphs' when big components stand side by side without horizontal overlap, else None."""
    lab = _components(mask)
    areas = np.bincount(lab.ravel())[1:]
    if len(areas) < 2:
        return None
    big = areas.max()
    cols = np.nonzero(mask)[1]
    ids = lab[mask] - 1
    first = np.full(len(areas), mask.shape[1]), np.zeros(len(areas), int)
    np.minimum.at(first[0], ids, cols)
    np.maximum.at(first[1], ids, cols + 1)
    spans = sorted((int(a), int(b)) for a, b, area in zip(*first, areas) if area >= SEVERAL_GLYPHS_SHARE * big)
    r0, r1, c0, c1 = ink_box(mask)
    groups, end, gap = 0, -1, 0
    for a, b in spans:
        if a >= end:
            groups += 1
            if end >= 0:
                gap = max(gap, a - end)
        end = max(end, b)
    if groups > 1 and (c1 - c0) >= SEVERAL_GLYPHS_ASPECT * (r1 - r0) and gap >= SEVERAL_GLYPHS_GAP * (r1 - r0):
        return f"{groups} glyphs side by side; give one glyph per image"
    return None


def ink_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    """(row0, row1, col0, col1), end-exclusive, of the ink."""
    rows, cols = np.nonzero(mask)
    return int(rows.min()), int(rows.max()) + 1, int(cols.min()), int(cols.max()) + 1


@dataclass(frozen=True)
class Measured:
    """One cleaned image and what placing it needs."""

    gray: np.ndarray  # float32 (H, W), paper = 1, ground flattened
    box: tuple  # ink box (row0, row1, col0, col1)
    char: str | None  # its letter when known
    inverted: bool  # it was light on dark

    def baseline_row(self, cap_pixels: float) -> float | None:
        """Where this image's baseline runs (a source row), from its letter's known bottom."""
        m = char_metrics().get(self.char) if self.char else None
        return None if m is None else self.box[1] + m["bottom"] * cap_pixels

    def cap_pixels(self) -> float | None:
        """This image's cap height in its own pixels, from its letter's known ink height."""
        m = char_metrics().get(self.char) if self.char else None
        if m is None:
            return None
        span = m["top"] - m["bottom"]
        return (self.box[1] - self.box[0]) / span if span > 0 else None


def _marked_pixels(gray: np.ndarray) -> int:
    """Pixels half the gray range away from the image's median tone (ink on paper, or paper in ink)."""
    return int(np.count_nonzero(np.abs(gray - np.median(gray)) > 0.5))


def measure(gray: np.ndarray, char: str | None = None, name: str = "image") -> Measured:
    """gray -> polarity -> background -> ink -> checks -> box. Raises :class:`InputError`."""
    if float(gray.std()) < UNIFORM_STD and _marked_pixels(gray) < LEAST_MARK_PIXELS:  # one flat tone: nothing to trace
        raise InputError(f"{name}: the image is all ink (nothing to trace)" if gray.mean() < 0.5
                         else f"{name}: the image has no ink (blank)")
    a, inverted = fix_polarity(gray)
    a = flatten_background(a)
    raw = a < INK_THRESHOLD
    if raw.mean() > ALL_INK_SHARE:
        raise InputError(f"{name}: the image is all ink (nothing to trace)")
    mask = ink_mask(a)
    if not mask.any():
        raise InputError(f"{name}: the image has no ink (blank)")
    problem = glyph_count_problem(mask)
    if problem:
        raise InputError(f"{name}: {problem}")
    # paint the removed specks as paper
    a = np.where(raw & ~mask, 1.0, a).astype(np.float32)
    return Measured(a, ink_box(mask), char, inverted)


def shared_cap_pixels(items: list[Measured], convention: Convention = DEFAULT) -> float | None:
    """One font's cap height in image pixels: the median over the images of known letter (None: none known)."""
    caps = [c for c in (m.cap_pixels() for m in items) if c]
    return float(np.median(caps)) if caps else None


def shared_baseline(items: list[Measured], cap_pixels: float | None) -> float | None:
    """The one baseline row of images that share a frame (the same height, letters whose baselines agree:
    :data:`SHARED_FRAME_SPREAD`), else None. Their widths may differ (a page cut into boxes as wide as
    each glyph): a mark that is no letter (a quote, a parenthesis) keeps its height in the frame."""
    if cap_pixels is None or len({m.gray.shape[0] for m in items}) != 1:
        return None
    rows = [r for r in (m.baseline_row(cap_pixels) for m in items) if r is not None]
    if len(rows) < MIN_LETTERS_FOR_SCALE:
        return None
    mid = float(np.median(rows))
    spread = float(np.median(np.abs(np.array(rows) - mid)))
    return mid if spread <= SHARED_FRAME_SPREAD * cap_pixels else None


def _placement(m: Measured, cap_pixels: float | None, convention: Convention,
               baseline_row: float | None) -> tuple[float, float, float, float]:
    """Where :func:`place` puts the ink box, before rounding to a grid: (canvas pixels per source
    pixel, width, height, the row of its bottom edge), canvas pixels; it is centred horizontally."""
    c = convention
    size = c.canvas
    px = size / 2.0  # canvas pixels per field unit
    r0, r1, c0, c1 = m.box
    h, w = r1 - r0, c1 - c0
    metrics = glyph_metrics().get(m.char) if m.char else None  # a mark (a quote, a comma) too
    src_cap = cap_pixels or h  # source pixels per cap height
    if baseline_row is not None:  # the ink's bottom, cap heights above the baseline
        bottom = (baseline_row - r1) / src_cap
    else:
        bottom = metrics["bottom"] if metrics else 0.0
    top = bottom + h / src_cap  # the ink's top, cap heights above the baseline
    k = c.cap_height * px / src_cap  # canvas pixels per source pixel
    k = min(k, (size - 2 * c.margin * px) / w)
    if top > 0:
        k = min(k, (c.baseline_y + 1.0 - c.margin) * px / (top * src_cap))
    if bottom < 0:
        k = min(k, (1.0 - c.margin - c.baseline_y) * px / (-bottom * src_cap))
    base_row = (c.baseline_y + 1.0) * px
    return k, w * k, h * k, base_row - bottom * src_cap * k


def fit_shrink(m: Measured, cap_pixels: float | None, convention: Convention = DEFAULT,
               baseline_row: float | None = None) -> float:
    """How much smaller than its written size :func:`place` draws a glyph to fit it on the canvas (1: not
    at all; 0.55: a descender that reaches far below the baseline, drawn at 55%)."""
    c = convention
    src_cap = cap_pixels or (m.box[1] - m.box[0])
    written = c.cap_height * c.canvas / 2.0 / src_cap
    return min(1.0, _placement(m, cap_pixels, convention, baseline_row)[0] / written)


def noise_level(gray: np.ndarray) -> float:
    """An image's noise in gray levels (0-1): the median absolute diagonal Haar detail over 0.6745
    (Donoho's estimate) over the 2 x 2 blocks of surely paper or surely ink (no edge in them) that
    are not clipped flat; 0 when fewer than a hundredth of such blocks are left unclipped, as in a
    clean drawing (its paper is 1 and its ink 0 but for the anti-aliased edge)."""
    n, m = gray.shape[0] // 2 * 2, gray.shape[1] // 2 * 2
    if n == 0 or m == 0:
        return 0.0
    g = np.asarray(gray[:n, :m], dtype=np.float32)
    b = g.reshape(n // 2, 2, m // 2, 2)
    from scipy.ndimage import maximum_filter, minimum_filter

    lo, hi = block_reduce(g, 2, np.minimum), block_reduce(g, 2)

    # each block and the 8 around it, edges repeated
    near_lo, near_hi = minimum_filter(lo, size=3, mode="nearest"), maximum_filter(hi, size=3, mode="nearest")
    flat = (near_lo > 0.75) | (near_hi < 0.25)
    live = flat & (lo < 1.0) & (hi > 0.0)
    if live.sum() < max(8, 0.01 * flat.sum()):
        return 0.0
    hh = (b[:, 0, :, 0] - b[:, 0, :, 1] - b[:, 1, :, 0] + b[:, 1, :, 1]) / 2.0
    return float(np.median(np.abs(hh[live]))) / 0.6745


#: A drawing noisier than this (gray levels, :func:`noise_level`) is a scan or photo: its ink's own level
#: is black (:func:`flatten_background`); a clean drawing's noise is 0, a scan's 0.005-0.02.
NOISY = 0.003
#: A drawing noisier than this (a photo of a page: 0.014-0.019 on the bench's; a flatbed scan's 0.007-0.012)
#: is followed no finer than the least detail: at 8x the canvas its noise became the outline (on the 8
#: val fonts' photos at 400 px: wiggle 0.49 and 3.2x the true points at 8x, 0.06 and 1.3x at 4x).
TOO_NOISY_FOR_DETAIL = 0.0125
#: The least detail a drawing is followed at when it is followed at its own: the canvas follow's own
#: grid (``follow.FollowSettings.upsample`` takes its default from here).
LEAST_DETAIL = 4
#: A drawing with at least this many of its pixels per canvas pixel (side) is followed at its own
#: resolution; below it the canvas holds what it has.
DETAIL_FROM = 1.5


def detail_factor(m: Measured, cap_pixels: float | None, convention: Convention = DEFAULT,
                  baseline_row: float | None = None, least: int = LEAST_DETAIL, most: int = 8) -> int:
    """How many times finer than the canvas a drawing is followed where :func:`place` puts it: as
    many times as it has pixels for, between ``least`` and ``most`` (``least`` when it is noisier than
    TOO_NOISY_FOR_DETAIL); 1 when it has fewer than DETAIL_FROM of its pixels per canvas pixel."""
    per_canvas = 1.0 / _placement(m, cap_pixels, convention, baseline_row)[0]
    if per_canvas < DETAIL_FROM or most <= 1:
        return 1
    r0, r1, c0, c1 = m.box
    if noise_level(m.gray[r0:r1, c0:c1]) > TOO_NOISY_FOR_DETAIL:
        most = least
    return int(min(most, max(least, round(per_canvas))))


def detail(m: Measured, cap_pixels: float | None, convention: Convention = DEFAULT,
           baseline_row: float | None = None, most: int = 8) -> np.ndarray | None:
    """The glyph placed as on the canvas on its finer grid (:func:`detail_factor`), or None when the
    canvas holds all it has."""
    o = detail_factor(m, cap_pixels, convention, baseline_row, most=most)
    return place(m, cap_pixels, convention, baseline_row, o) if o > 1 else None


def place(m: Measured, cap_pixels: float | None, convention: Convention = DEFAULT,
          baseline_row: float | None = None, oversample: int = 1) -> np.ndarray:
    """Scale the ink so that ``cap_pixels`` source pixels are the cap height (None: the ink box is
    the cap height), centre it horizontally and stand it on the baseline: ``baseline_row`` (a
    source row shared by the font's images) when given, else by its letter's known bottom
    (descenders below it). Shrinks to fit the canvas if it must. -> float32 (S, S), paper = 1.
    ``oversample`` o: the same placement on a canvas o times finer, (S*o, S*o). Placed exactly, not
    rounded to a pixel (Lanczos resampling of the source over the grid's square), so the ink keeps its
    proportions on every grid; beyond its ink box and a pixel round it the canvas is paper."""
    from PIL import Image

    k, w, h, bottom_row = _placement(m, cap_pixels, convention, baseline_row)
    r0, r1, c0, c1 = m.box
    o, size = oversample, convention.canvas * oversample
    K = k * o  # grid pixels per source pixel
    left, bottom = (size - w * o) / 2.0, bottom_row * o  # the ink box's left and bottom edges on the grid
    # the grid's square in source coordinates; the source padded with paper to cover it
    box = [c0 - left / K, r1 - bottom / K, c0 + (size - left) / K, r1 + (size - bottom) / K]
    H, W = m.gray.shape
    pad = 2 + int(np.ceil(max(0.0, -box[0], -box[1], box[2] - W, box[3] - H)))
    src = np.pad(m.gray.astype(np.float32), pad, constant_values=1.0)
    im = Image.fromarray(src, mode="F").resize((size, size), Image.LANCZOS, box=tuple(b + pad for b in box))
    # paper beyond the ink box and a pixel around it (what the ink box leaves out is the ground)
    rs, re = max(0, int(np.floor(bottom - h * o)) - 1), min(size, int(np.ceil(bottom)) + 1)
    cs, ce = max(0, int(np.floor(left)) - 1), min(size, int(np.ceil(left + w * o)) + 1)
    canvas = np.ones((size, size), np.float32)
    canvas[rs:re, cs:ce] = np.asarray(im, dtype=np.float32)[rs:re, cs:ce]
    return np.clip(canvas, 0.0, 1.0)


def on_canvas_placement(gray: np.ndarray, m: Measured, convention: Convention = DEFAULT,
                        any_height: bool = False) -> bool:
    """Whether a canvas-sized image stands as the convention puts glyphs: centred, dark on light, and
    (unless its letter descends, or ``any_height``: its set's frame is the convention's) on the
    baseline. Its scale is judged over the whole set."""
    c = convention
    if gray.shape != (c.canvas, c.canvas) or m.inverted:
        return False
    px = c.canvas / 2.0
    r0, r1, c0, c1 = m.box
    metrics = glyph_metrics().get(m.char) if m.char else None
    descends = metrics is not None and metrics["bottom"] < -0.05
    on_base = any_height or descends or abs(r1 - (c.baseline_y + 1.0) * px) <= 1.0
    return abs((c0 + c1) / 2.0 - c.canvas / 2.0) <= 1.0 and on_base


def normalise_all(images: list[tuple[np.ndarray | InputError, str | None, str]],
                  convention: Convention = DEFAULT) -> list[np.ndarray | InputError]:
    """One font's images [(gray or the error reading it, letter or None, name)] -> canvas glyphs
    sharing one scale, or each image's :class:`InputError` in its place.

    Canvas-sized images standing as the convention says pass through unchanged when the set's
    scale (the median over its letters of known size) is the convention's, or cannot be told."""
    return [x if isinstance(x, InputError) else x[0] for x in normalise_fine(images, convention, 1)]


def normalise_fine(images: list[tuple[np.ndarray | InputError, str | None, str]],
                   convention: Convention = DEFAULT, most_detail: int = 8) -> list[tuple | InputError]:
    """:func:`normalise_all`, each glyph also placed on a canvas as many times finer as its source
    has pixels for (:func:`detail_factor`, at most ``most_detail``; None when the canvas holds
    them all): [(canvas, fine or None)]. The fine canvas is the same placement (:func:`place`), so
    the outline can follow the detail the canvas loses."""
    c = convention
    measured = []
    for g, ch, name in images:
        if isinstance(g, InputError):
            measured.append(g)
            continue
        try:
            measured.append(measure(g, ch, name))
        except InputError as exc:
            measured.append(exc)
    good = [m for m in measured if isinstance(m, Measured)]
    cap = shared_cap_pixels(good, c)
    known = len([m for m in good if m.cap_pixels()])
    set_scale_ok = cap is None or known < MIN_LETTERS_FOR_SCALE \
        or abs(cap / (c.cap_height * c.canvas / 2.0) - 1.0) <= PASS_THROUGH_SCALE
    base = shared_baseline(good, cap)
    # canvas-sized images sharing a baseline near the convention's are in the convention: each keeps
    # its own height (beads that hang below the line, a bouncing script)
    in_frame = base is not None and all(m.gray.shape == (c.canvas, c.canvas) for m in good) \
        and abs(base - (c.baseline_y + 1.0) * c.canvas / 2.0) <= CONVENTION_FRAME_SLACK
    out = []
    for (g, _, _), m in zip(images, measured):
        if isinstance(m, InputError):
            out.append(m)
        elif set_scale_ok and on_canvas_placement(g, m, c, any_height=in_frame):
            out.append((g.astype(np.float32), None))
        else:
            out.append((place(m, cap, c, base), detail(m, cap, c, base, most_detail)))
    return out


def normalise(images: list[tuple[np.ndarray, str | None, str]], convention: Convention = DEFAULT) -> list[np.ndarray]:
    """:func:`normalise_all`, raising the first image's error."""
    out = normalise_all(images, convention)
    for o in out:
        if isinstance(o, InputError):
            raise o
    return out


def read_all(paths: list[Path]) -> list[np.ndarray | InputError]:
    out = []
    for p in paths:
        try:
            out.append(read_image(p))
        except InputError as exc:
            out.append(exc)
    return out


def load_glyph_images(paths: list[Path], chars: list[str | None] | None = None,
                      convention: Convention = DEFAULT) -> list[np.ndarray]:
    """Read and normalise one font's images (one scale for all): float32 (S, S) each, paper = 1.
    Each image's letter (``chars``, else its file name's: :func:`glyph2vec.files.char_from_filename`)
    places it. Raises :class:`InputError`."""
    chars = chars or [None] * len(paths)
    chars = [ch if ch is not None else char_from_filename(p) for p, ch in zip(paths, chars)]
    return normalise([(read_image(p), ch, str(p)) for p, ch in zip(paths, chars)], convention)


def load_glyph_image(path: Path, char: str | None = None, convention: Convention = DEFAULT) -> np.ndarray:
    """One image as a glyph in the convention (:func:`load_glyph_images`)."""
    return load_glyph_images([path], [char], convention)[0]


def collect_images(inputs) -> list[Path]:
    """Image files of the inputs: files as given, folders searched (sorted, recursively). A link is not
    followed out of the folder it lies in, nor a linked folder at all (no loop, no file outside); a file
    given twice (or by a link and by its name) is read once."""
    import os

    from ..files import is_within, unique_paths

    out = []
    for item in inputs:
        item = Path(item)
        if item.is_dir():
            top = os.path.realpath(item)
            found = []
            for folder, dirs, files in os.walk(item):  # linked folders are not walked into
                dirs.sort()
                for name in files:
                    p = Path(folder) / name
                    if p.suffix.lower() not in IMAGE_SUFFIXES or not p.is_file():
                        continue
                    if p.is_symlink() and not is_within(os.path.realpath(p), top):
                        continue  # a link out of the folder
                    found.append(p)
            out += sorted(found)
        else:
            out.append(item)
    return unique_paths(out)

