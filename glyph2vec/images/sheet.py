"""Alphabet sheets: one page of letters -> its glyphs, each placed like a glyph of a folder.

A page is split in small pure steps over arrays::

    to_gray -> fix_polarity -> flatten_background -> ink
      -> remove_rules (a template's boxes and guide lines) -> deskew
      -> components (specks dropped) -> rows (of letter bodies) -> glyphs (parts grouped)
      -> one scale and one baseline per row -> normalize.place

Letters are given in reading order (rows top to bottom, left to right within a row), or read
later by the classifier. Each row keeps its own scale and baseline: a letter keeps its size and its
height over its row's baseline, which comes from the letters known to sit on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..shapes.convention import DEFAULT, Convention, char_metrics
from ..errors import InputError, plural
from .normalize import (INK_THRESHOLD, UNIFORM_STD, Measured, detail, fix_polarity, flatten_background,
                        glyph_count_problem, ink_mask, place, read_image)

#: An image narrower or lower than this many pixels is never a sheet of letters.
SHEET_MIN_SIDE = 16
#: A straight ink run at least this many median letter heights long is a rule of the template
#: (a guide line, a box's side), not a stroke.
RULE_LETTERS = 1.6
#: Thickest rule whose crossing strokes are kept whole, pixels.
MAX_RULE_PX = 8
#: A component whose ink lies mostly (this share) within RECT_BAND of its box's sides is a drawn box.
RECT_SHARE = 0.85
RECT_BAND = 0.08  # ... of the box's shorter side
#: Skew searched for, degrees either way, and the search step.
MAX_SKEW = 6.0
SKEW_STEP = 0.1
SKEW_COARSE = 0.5  # the first pass's step
#: Components smaller than this share of the squared stroke width are specks (a dot of i is about 0.8).
SPECK_STROKES = 0.25
#: A component at least this share of the median component's height is a letter body (rows are made of
#: bodies; dots, tails and accents join the body they stand over).
BODY_HEIGHT = 0.45
#: Parts whose horizontal extents overlap by this share of the narrower one belong to one letter.
SAME_LETTER_OVERLAP = 0.5
#: A dot or accent joins a body at most this many median letter heights above or below it.
PART_REACH = 0.8
#: Pixels of paper kept around each glyph's ink (antialiasing), as a share of the median stroke width.
FRINGE_STROKES = 0.5
#: Letters that stand on the baseline, by their known bottom (cap heights) within this of zero.
ON_BASELINE = 0.03
#: In a row of unknown letters, this quantile of the glyphs' heights above the baseline is the cap height.
UNKNOWN_CAP_QUANTILE = 0.9
#: A page whose largest component covers this share of its ink box is one blob, not letters; so is one
#: of fewer than three components whose largest one's box covers ONE_BLOB_BOX of the ink box.
ONE_BLOB_SHARE = 0.6
ONE_BLOB_BOX = 0.8


@dataclass(frozen=True)
class SheetGlyph:
    """One found glyph of a page (coordinates of the deskewed page)."""

    row: int  # its row, from 0 at the top
    box: tuple  # ink box (row0, row1, col0, col1), end-exclusive
    frame: tuple  # the crop that holds it: its row's band and its own columns (row0, row1, col0, col1)
    gray: np.ndarray  # the crop, float32, paper = 1, other glyphs' ink painted as paper


@dataclass(frozen=True)
class Sheet:
    page: np.ndarray  # the cleaned, deskewed page, float32, paper = 1
    skew: float  # degrees the page was turned back
    glyphs: tuple  # SheetGlyph in reading order
    rules_removed: int  # template pixels removed


def _label(mask: np.ndarray) -> tuple[np.ndarray, int]:
    from scipy.ndimage import label

    lab, n = label(mask, structure=np.ones((3, 3), dtype=bool))
    return lab, n


def page_ink(gray: np.ndarray, name: str = "sheet") -> tuple[np.ndarray, np.ndarray]:
    """gray -> (cleaned page, ink mask). Raises InputError for a blank or flat page."""
    if float(gray.std()) < UNIFORM_STD:
        raise InputError(f"{name}: the page is {'all ink' if gray.mean() < 0.5 else 'blank'} (no letters to split)")
    a, _ = fix_polarity(gray)
    a = flatten_background(a)
    # most of a page is paper: its median is the paper's level (a border, where flatten_background
    # looks, may be a scanner's white margin or a photo's dark edge)
    paper, lo = float(np.median(a)), float(np.percentile(a, 0.5))
    if paper - lo > 0.05:
        a = np.clip((a - lo) / (paper - lo), 0.0, 1.0).astype(np.float32)
    mask = a < INK_THRESHOLD
    if not mask.any():
        raise InputError(f"{name}: the page is blank (no letters to split)")
    return a, mask


def _runs(mask: np.ndarray, length: int) -> np.ndarray:
    """Pixels of horizontal runs of ink at least ``length`` long (each run a component of a row)."""
    from scipy.ndimage import label

    lab, _ = label(mask, structure=np.array([[0, 0, 0], [1, 1, 1], [0, 0, 0]], dtype=bool))
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    return (sizes >= length)[lab]


def _rule_pixels(mask: np.ndarray, length: int) -> np.ndarray:
    """Straight horizontal and vertical lines at least ``length`` long, where no stroke crosses them."""
    from scipy.ndimage import binary_dilation

    across_lines = ((0, _runs(mask, length)), (1, _runs(mask.T, length).T))
    lines = across_lines[0][1] | across_lines[1][1]
    if not lines.any():
        return lines
    # keep the ink of strokes that cross a line: a pixel of a horizontal line with ink just above and
    # just below it (beyond the line's thickness) belongs to a stroke too
    keep = np.zeros_like(lines)
    for axis, lm in across_lines:
        if not lm.any():
            continue
        across = lm.sum(axis=axis)
        thick = min(MAX_RULE_PX, int(np.median(across[across > 0])) + 1)  # the line's thickness, and a pixel
        off = mask & ~binary_dilation(lm, iterations=1)
        keep |= lm & np.roll(off, thick + 1, axis=axis) & np.roll(off, -(thick + 1), axis=axis)
    return lines & ~keep


def _stroke_width(mask: np.ndarray) -> float:
    """Median stroke width of the ink, pixels (twice the median of the distance-transform ridge)."""
    from scipy.ndimage import distance_transform_edt, maximum_filter

    d = distance_transform_edt(mask)
    ridge = (d > 0) & (d >= maximum_filter(d, size=3))
    return float(2.0 * np.median(d[ridge])) if ridge.any() else 1.0


def _boxes(lab: np.ndarray, n: int):
    """Each component's (row0, row1, col0, col1, area), index k-1 for label k."""
    from scipy.ndimage import find_objects

    areas = np.bincount(lab.ravel(), minlength=n + 1)
    return [(sl[0].start, sl[0].stop, sl[1].start, sl[1].stop, int(areas[k]))
            for k, sl in enumerate(find_objects(lab), start=1)]


def _hollow_boxes(mask: np.ndarray, letter_height: float) -> np.ndarray:
    """Pixels of components that are drawn boxes: hollow rectangles at least half a letter tall."""
    lab, n = _label(mask)
    out = np.zeros_like(mask)
    for k, (r0, r1, c0, c1, area) in enumerate(_boxes(lab, n), start=1):
        h, w = r1 - r0, c1 - c0
        band = max(2, int(RECT_BAND * min(h, w)))
        if min(h, w) < 0.5 * letter_height or h <= 2 * band or w <= 2 * band:
            continue
        comp = lab[r0:r1, c0:c1] == k
        inner = int(comp[band:-band, band:-band].sum())
        sides = [comp[:band].any(axis=0).mean(), comp[-band:].any(axis=0).mean(),
                 comp[:, :band].any(axis=1).mean(), comp[:, -band:].any(axis=1).mean()]
        if (area - inner) / area >= RECT_SHARE and min(sides) > 0.9:
            rim = np.ones_like(comp)
            rim[band:-band, band:-band] = False
            out[r0:r1, c0:c1] |= comp & rim
    return out


def remove_rules(a: np.ndarray, mask: np.ndarray, letter_height: float) -> tuple[np.ndarray, np.ndarray, int]:
    """A template's drawn boxes and guide lines, removed: components that are hollow rectangles, then
    straight runs longer than RULE_LETTERS letter heights. -> (page, mask, pixels removed)."""
    rules = _hollow_boxes(mask, letter_height)
    rules |= _rule_pixels(mask & ~rules, max(8, int(RULE_LETTERS * letter_height)))
    removed = int(rules.sum())
    if removed:
        a = np.where(rules, 1.0, a).astype(np.float32)
        mask = mask & ~rules
    return a, mask, removed


def estimate_skew(mask: np.ndarray) -> float:
    """Degrees the rows of ink run off the horizontal (positive: they rise to the right), found where
    the horizontal projection of the ink is sharpest."""
    rows, cols = np.nonzero(mask)
    if len(rows) > 400_000:  # a sample is enough
        pick = np.random.default_rng(0).choice(len(rows), 400_000, replace=False)
        rows, cols = rows[pick], cols[pick]
    def sharpness(deg: float) -> float:
        t = np.deg2rad(deg)
        y = rows * np.cos(t) + cols * np.sin(t)
        hist = np.bincount((y - y.min()).astype(np.int64))
        return float((hist.astype(np.float64) ** 2).sum())

    # coarse, then fine around the best coarse angle
    coarse = np.arange(-MAX_SKEW, MAX_SKEW + 1e-9, SKEW_COARSE)
    best = float(coarse[int(np.argmax([sharpness(d) for d in coarse]))])
    fine = np.arange(best - SKEW_COARSE, best + SKEW_COARSE + 1e-9, SKEW_STEP)
    return float(fine[int(np.argmax([sharpness(d) for d in fine]))])


def deskew(a: np.ndarray, deg: float) -> np.ndarray:
    """The page turned by ``deg`` degrees (counter-clockwise), paper filling the corners."""
    if abs(deg) < 1e-6:
        return a
    from PIL import Image

    im = Image.fromarray(a.astype(np.float32), mode="F")
    return np.asarray(im.rotate(-deg, resample=Image.BICUBIC, expand=True, fillcolor=1.0), dtype=np.float32).clip(0, 1)


def _median_height(boxes) -> float:
    return float(np.median([b[1] - b[0] for b in boxes])) if boxes else 1.0


def _rows_of(bodies: list[int], boxes) -> list[list[int]]:
    """Letter bodies grouped into rows: bodies whose middle halves overlap vertically share a row."""
    spans = sorted(((boxes[k][0] + (boxes[k][1] - boxes[k][0]) / 4, boxes[k][1] - (boxes[k][1] - boxes[k][0]) / 4, k)
                    for k in bodies))
    rows, end = [], -np.inf
    for lo, hi, k in spans:
        if lo > end:
            rows.append([])
        rows[-1].append(k)
        end = max(end, hi) if lo <= end else hi
    return rows


def _overlap(a, b) -> float:
    """Horizontal overlap of two boxes as a share of the narrower."""
    inter = min(a[3], b[3]) - max(a[2], b[2])
    return inter / max(1, min(a[3] - a[2], b[3] - b[2]))


def _refuse_one_blob(boxes, name: str) -> None:
    """A page whose ink is one shape (a photo, a filled page) holds no letters apart."""
    r0, r1 = min(b[0] for b in boxes), max(b[1] for b in boxes)
    c0, c1 = min(b[2] for b in boxes), max(b[3] for b in boxes)
    big = max(boxes, key=lambda b: b[4])
    h, w = big[1] - big[0], big[3] - big[2]
    if big[4] >= ONE_BLOB_SHARE * (r1 - r0) * (c1 - c0) or \
            (len(boxes) < 3 and h * w >= ONE_BLOB_BOX * (r1 - r0) * (c1 - c0)):
        raise InputError(f"{name}: the ink is one shape ({h}x{w} px), not letters apart from one another")


def _letter_height(boxes, shape, stroke: float) -> float:
    """The median height of the sizeable parts smaller than half the page (not rules or grids)."""
    sized = [b for b in boxes if b[4] >= SPECK_STROKES * stroke ** 2]
    plain = [b for b in sized if (b[1] - b[0]) < 0.5 * shape[0] and (b[3] - b[2]) < 0.5 * shape[1]]
    return _median_height(plain or sized)


def _letters(rows: list[list[int]], parts: list[int], boxes, med_h: float) -> list[tuple[int, list[int]]]:
    """Rows of bodies -> letters (row, component indices): bodies over one another in a row (a script
    Q's tail, a broken stroke) are one letter; dots, accents and loose parts join the letter they
    stand over or under, within PART_REACH letter heights (else they are dropped)."""
    letters = []
    for ri, row in enumerate(rows):
        groups = []
        for k in sorted(row, key=lambda k: boxes[k][2]):
            for g in groups:
                if any(_overlap(boxes[k], boxes[j]) >= SAME_LETTER_OVERLAP for j in g):
                    g.append(k)
                    break
            else:
                groups.append([k])
        letters += [(ri, g) for g in groups]
    for k in parts:
        b, best, best_d = boxes[k], None, None
        for li, (_, g) in enumerate(letters):
            gb = _group_box(g, boxes)
            d = max(gb[0] - b[1], b[0] - gb[1], 0)
            if _overlap(b, gb) >= SAME_LETTER_OVERLAP and d <= PART_REACH * med_h and (best_d is None or d < best_d):
                best, best_d = li, d
        if best is not None:
            letters[best][1].append(k)
    return letters


def _crops(a: np.ndarray, lab: np.ndarray, letters, boxes, n_rows: int, fringe: int) -> list[SheetGlyph]:
    """Each letter cut out in reading order: its row's band, its own columns, ``fringe`` pixels of paper
    around its ink kept (antialiasing), everything else -- a neighbour's ink too -- painted as paper."""
    from scipy.ndimage import binary_dilation

    out = []
    for ri in range(n_rows):
        mine = sorted(((g, _group_box(g, boxes)) for r, g in letters if r == ri), key=lambda gb: gb[1][2] + gb[1][3])
        band0 = max(0, min(gb[0] for _, gb in mine) - fringe)
        band1 = min(a.shape[0], max(gb[1] for _, gb in mine) + fringe)
        for g, gb in mine:
            c0, c1 = max(0, gb[2] - fringe), min(a.shape[1], gb[3] + fringe)
            labels = lab[band0:band1, c0:c1]
            own = np.isin(labels, [k + 1 for k in g])
            near = binary_dilation(own, iterations=fringe) & ~((labels > 0) & ~own)
            out.append(SheetGlyph(ri, gb, (band0, band1, c0, c1),
                                  np.where(near, a[band0:band1, c0:c1], 1.0).astype(np.float32)))
    return out


def split_sheet(gray: np.ndarray, name: str = "sheet") -> Sheet:
    """A page of letters -> its glyphs in reading order. Raises InputError for a page that holds none,
    or one blob."""
    a, mask = page_ink(gray, name)
    lab, n = _label(mask)
    boxes = _boxes(lab, n)
    if not boxes:
        raise InputError(f"{name}: the page is blank (no letters to split)")
    _refuse_one_blob(boxes, name)
    stroke = _stroke_width(mask)
    a, mask, removed = remove_rules(a, mask, _letter_height(boxes, mask.shape, stroke))
    skew = estimate_skew(mask)
    if abs(skew) >= SKEW_STEP:
        a = deskew(a, skew)
        mask = a < INK_THRESHOLD
    lab, n = _label(mask)
    boxes = _boxes(lab, n)
    keep = [k for k, b in enumerate(boxes) if b[4] >= SPECK_STROKES * stroke ** 2]  # specks dropped
    if not keep:
        raise InputError(f"{name}: only specks on the page (no letters to split)")
    med_h = _median_height([boxes[k] for k in keep])
    bodies = [k for k in keep if boxes[k][1] - boxes[k][0] >= BODY_HEIGHT * med_h]
    parts = sorted(set(keep) - set(bodies))
    rows = _rows_of(bodies, boxes)
    letters = _letters(rows, parts, boxes, med_h)
    glyphs = _crops(a, lab, letters, boxes, len(rows), max(1, int(round(FRINGE_STROKES * stroke))))
    return Sheet(a, skew, tuple(glyphs), removed)


def _group_box(g, boxes) -> tuple:
    return (min(boxes[k][0] for k in g), max(boxes[k][1] for k in g), min(boxes[k][2] for k in g),
            max(boxes[k][3] for k in g))


def check_count(sheet: Sheet, chars: list[str], name: str = "sheet") -> None:
    """The found glyphs must be as many as the letters named."""
    if len(sheet.glyphs) != len(chars):
        per_row = np.bincount([g.row for g in sheet.glyphs]).tolist() if sheet.glyphs else []
        raise InputError(f"{name}: found {plural(len(sheet.glyphs), 'glyph')} in {plural(len(per_row), 'row')} "
                         f"({', '.join(map(str, per_row))}), but --chars names {len(chars)}")


def _measured(g: SheetGlyph, char: str | None) -> Measured:
    r0, r1, c0, c1 = g.frame
    b = g.box
    return Measured(g.gray, (b[0] - r0, b[1] - r0, b[2] - c0, b[3] - c0), char, False)


def row_frames(sheet: Sheet, chars: list[str | None]) -> dict[int, tuple[float, float]]:
    """Each row's (cap height in pixels, baseline row in its band's coordinates): the median over its
    letters of known size, and over its letters known to stand on the baseline. A row of unknown
    letters stands on the median of its glyphs' bottoms; its cap height is the page's: the
    UNKNOWN_CAP_QUANTILE of the heights above their rows' baselines of the page's unknown glyphs
    (a row of x-height letters alone says nothing of its scale)."""
    metrics = char_metrics()
    known, unknown = {}, {}
    for ri in sorted({g.row for g in sheet.glyphs}):
        items = [_measured(g, c) for g, c in zip(sheet.glyphs, chars) if g.row == ri]
        caps = [x for x in (m.cap_pixels() for m in items) if x]
        cap = float(np.median(caps)) if caps else None
        rows = [m.baseline_row(cap) for m in items
                if cap and m.char in metrics and abs(metrics[m.char]["bottom"]) <= ON_BASELINE]
        base = float(np.median(rows)) if rows else float(np.median([m.box[1] for m in items]))
        if cap is None:
            unknown[ri] = (base, [base - m.box[0] for m in items])
        else:
            known[ri] = (cap, base)
    if unknown:
        cap = float(np.quantile([h for _, hs in unknown.values() for h in hs], UNKNOWN_CAP_QUANTILE))
        known.update({ri: (max(cap, 1.0), base) for ri, (base, _) in unknown.items()})
    return known


def place_glyphs(sheet: Sheet, chars: list[str | None], convention: Convention = DEFAULT,
                 most_detail: int = 1) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """Every glyph on the canvas, one scale and one baseline per row: [(canvas, finer canvas or None)]
    (finer as its pixels allow, at most ``most_detail`` times: :func:`normalize.detail`)."""
    frames = row_frames(sheet, chars)
    out = []
    for g, c in zip(sheet.glyphs, chars):
        cap, base = frames[g.row]
        m = _measured(g, c)
        out.append((place(m, cap, convention, base), detail(m, cap, convention, base, most_detail)))
    return out


def preview_png(sheet: Sheet, labels: list[str], path) -> None:
    """The page with each found glyph boxed and labelled (its letter, or '?'), written as PNG."""
    import io

    from PIL import Image, ImageDraw

    from ..files import write_atomic

    im = Image.fromarray(np.round(sheet.page * 255).astype(np.uint8)).convert("RGB")
    draw = ImageDraw.Draw(im)
    size = max(10, int(_median_height([g.box for g in sheet.glyphs]) * 0.3)) if sheet.glyphs else 10
    try:
        from PIL import ImageFont

        font = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1
        font = None
    for g, text in zip(sheet.glyphs, labels):
        r0, r1, c0, c1 = g.box
        colour = (200, 30, 30) if text.startswith("?") else (20, 90, 220)
        draw.rectangle([c0 - 2, r0 - 2, c1 + 1, r1 + 1], outline=colour, width=2)
        draw.text((c0, max(0, r0 - size - 4)), text, fill=colour, font=font)
    buf = io.BytesIO()
    im.save(buf, format="PNG")
    write_atomic(path, buf.getvalue())


def sheet_of(path: Path):
    """The image split into its glyphs (a :class:`~glyph2vec.images.sheet.Sheet`) when it holds several:
    glyphs side by side, or rows of them (a stencil letter's pieces stand in one row); else None."""
    gray = read_image(path)
    if min(gray.shape) < SHEET_MIN_SIDE:  # a strip a few pixels across holds one glyph at most
        return None
    a, _ = fix_polarity(gray)
    mask = ink_mask(flatten_background(a))
    if not mask.any():
        return None
    side_by_side = glyph_count_problem(mask) is not None
    try:
        page = split_sheet(gray, str(path))
    except InputError:
        if side_by_side:
            raise
        return None
    rows = np.bincount([g.row for g in page.glyphs])
    return page if side_by_side or int((rows >= 2).sum()) >= 2 else None


#: An image at least this many pixels on a side may be a page of letters (a drawing of one is smaller),
#: taken to hold the alphabet's 62 glyphs until it is split.
PAGE_SIDE, PAGE_GLYPHS = 512, 62


def glyphs_expected(paths: list) -> int:
    """How many glyphs a folder or an image will give, roughly, before reading it: one an image, or many
    for a single image large enough to be a page of letters (its header only is read)."""
    from PIL import Image

    if len(paths) != 1:
        return len(paths)
    try:
        with Image.open(paths[0]) as im:
            return PAGE_GLYPHS if max(im.size) >= PAGE_SIDE else 1
    except Exception:  # noqa: BLE001 - an unreadable image is reported when it is read
        return 1
