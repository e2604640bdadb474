"""A filled template page read back (:mod:`glyph2vec.images.template`), from a scan or a photograph:
find the four corner marks, undo the perspective, read the layout code, and take each cell's ink as its
character's glyph, placed by the printed guide lines (the baseline and cap height are the template's,
not guessed).

Steps, each a small function over arrays::

    gray -> paper_level (uneven light divided out) -> corner marks (ring-and-dot components)
      -> homography (page mm -> image px, the rotation the code reads in) -> layout code
      -> the page resampled at READ_PX_PER_MM -> ink components -> each given to the cell holding
         most of it -> glyphs placed on the canvas (normalize.place, the cell's baseline and cap)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..charsets import key_char
from ..errors import plural
from .normalize import INK_THRESHOLD, Measured, detail, fit_shrink, ground_of, place
from .template import (CODE_COLUMNS, CODE_MODULE, MARK, PAPERS, PRINT_DARKEST, Layout, TemplateError,
                       code_origin, code_rows, decode_code, layout)

#: The page is resampled at this many pixels a millimetre to be read (a 20 mm cell's cap: 90 px).
READ_PX_PER_MM = 8.0
#: Paper level: estimated on a copy about this many pixels on a side, with a max filter of this share of it.
LEVEL_SIDE, LEVEL_FILTER = 256, 0.04
#: Ink: darker than this share of the paper's level (the printed guides and labels are lighter).
SCAN_INK = min(INK_THRESHOLD, PRINT_DARKEST - 0.12)
#: A corner mark is at least this share of the image's shorter side across.
MARK_LEAST = 0.012
#: A mark's dot to its ring, by area: 9 to 40 modules printed; accepted within these.
DOT_RING = (0.12, 0.5)
#: The corners' angles may be this far from square (degrees), and a side of the marks' quadrilateral this
#: many times longer than the side across (the near edge of a page seen at an angle), before the
#: perspective is beyond reach (about 35 degrees of tilt; the marks are lost beyond 45 at 150 dpi).
MOST_CORNER_ANGLE = 30.0
MOST_FORESHORTENING = 1.3
#: Ink of a cell reaching this far beyond its writing area (mm) is reported as running over its border.
OVERRUN_MM = 1.0
#: Ink components smaller than this (mm^2) are specks of the paper, not writing.
SPECK_MM2 = 0.2
#: Paper kept round a glyph's ink (antialiasing), mm.
FRINGE_MM = 0.3


@dataclass(frozen=True)
class ReadPage:
    """A template page read back."""

    name: str  # the file it came from
    layout: Layout
    number: int  # page number, from 0
    glyphs: tuple  # (Cell, Measured, cap pixels, baseline row, ink box in page mm (y0, y1, x0, x1)) of each cell with ink
    empty: tuple  # the cells with no ink
    overruns: tuple  # the cells whose ink runs over their writing area
    page: np.ndarray  # the page resampled at READ_PX_PER_MM, paper = 1


def paper_level(gray: np.ndarray) -> np.ndarray:
    """The image divided by its paper's level (uneven light, a shadow), paper ~1, ink dark."""
    def sizes(f, small_shape):
        k = max(3, int(LEVEL_FILTER * max(small_shape)) | 1)
        return k, k

    g = np.maximum(ground_of(gray, LEVEL_SIDE, sizes), 0.05)
    return np.clip(gray / g, 0.0, 1.0).astype(np.float32)


def find_marks(level: np.ndarray) -> list[tuple[float, float]]:
    """Centres (x, y), image pixels, of the ring-and-dot marks: an ink ring with one hole, square-ish,
    holding one dot near its middle."""
    from scipy import ndimage

    ink = level < SCAN_INK
    lab, n = ndimage.label(ink, structure=np.ones((3, 3), bool))
    if n == 0:
        return []
    least = (MARK_LEAST * min(level.shape)) ** 2 * 0.5
    sizes = np.bincount(lab.ravel())
    found = []
    for k, sl in enumerate(ndimage.find_objects(lab), 1):
        if sl is None or sizes[k] < least:
            continue
        hh, ww = sl[0].stop - sl[0].start, sl[1].stop - sl[1].start
        if not 0.5 <= hh / ww <= 2.0:
            continue
        ring = lab[sl] == k
        filled = ndimage.binary_fill_holes(ring)
        if filled.sum() < 0.55 * hh * ww:
            continue
        hole = filled & ~ring
        inner = np.unique(lab[sl][hole])
        inner = inner[inner != 0]
        if len(inner) != 1 or not 0.2 <= hole.sum() / filled.sum() <= 0.8:
            continue
        dot = lab[sl] == inner[0]
        if dot.sum() != sizes[inner[0]] or not DOT_RING[0] <= dot.sum() / ring.sum() <= DOT_RING[1]:
            continue  # the dot must lie wholly inside the ring
        ys, xs = np.nonzero(dot)
        fy, fx = np.nonzero(filled)
        cy, cx = ys.mean(), xs.mean()
        if math.hypot(cy - fy.mean(), cx - fx.mean()) > 0.15 * math.sqrt(filled.sum()):
            continue
        found.append((sl[1].start + cx + 0.5, sl[0].start + cy + 0.5))
    return found


def homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray | None:
    """The 3x3 projective map taking the 4 points ``src`` (x, y) onto ``dst`` (scikit-image's
    :class:`~skimage.transform.ProjectiveTransform`, estimated from the four pairs), normalised so that its
    last entry is 1; None when scikit-image finds none (the marks all at one point: no page is read)."""
    from skimage.transform import ProjectiveTransform

    tf = ProjectiveTransform.from_estimate(np.asarray(src, np.float64), np.asarray(dst, np.float64))
    return tf.params / tf.params[2, 2] if tf else None


def project(Hm: np.ndarray, x, y):
    """Points (x, y) through a homography (scikit-image's :class:`~skimage.transform.ProjectiveTransform`)."""
    from skimage.transform import ProjectiveTransform

    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    out = ProjectiveTransform(matrix=Hm)(np.column_stack([x.ravel(), y.ravel()]))
    return out[:, 0].reshape(x.shape), out[:, 1].reshape(y.shape)


def _corners(marks: list, name: str) -> np.ndarray:
    """The four marks of the page's corners, in the image's order top-left, top-right, bottom-right,
    bottom-left (the extreme ones, when writing made more)."""
    pts = np.asarray(marks, dtype=np.float64)
    s, d = pts[:, 0] + pts[:, 1], pts[:, 0] - pts[:, 1]
    picked = [int(np.argmin(s)), int(np.argmax(d)), int(np.argmax(s)), int(np.argmin(d))]
    if len(set(picked)) < 4:
        raise TemplateError(f"{name}: the template's corner marks are not at the page's four corners")
    quad = pts[picked]
    sides = [float(np.linalg.norm(quad[(k + 1) % 4] - quad[k])) for k in range(4)]
    ratio = max(max(sides[0], sides[2]) / min(sides[0], sides[2]), max(sides[1], sides[3]) / min(sides[1], sides[3]))
    if ratio > MOST_FORESHORTENING:
        raise TemplateError(f"{name}: the page is photographed too much at an angle (its far edge {ratio:.2f} "
                            "times shorter than its near one); take the picture from above the page")
    for k in range(4):
        a, b, c = quad[k - 1], quad[k], quad[(k + 1) % 4]
        u, v = a - b, c - b
        ang = math.degrees(math.acos(np.clip(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)), -1, 1)))
        if abs(ang - 90.0) > MOST_CORNER_ANGLE:
            raise TemplateError(f"{name}: the page is photographed too much at an angle (a corner at "
                                f"{ang:.0f} degrees); take the picture from above the page")
    return quad


def _sample(level: np.ndarray, Hm: np.ndarray, xs_mm, ys_mm) -> np.ndarray:
    """The leveled image at page points (mm), bilinear; paper beyond the image."""
    from scipy.ndimage import map_coordinates

    x, y = project(Hm, np.asarray(xs_mm, float), np.asarray(ys_mm, float))
    return map_coordinates(level, [y - 0.5, x - 0.5], order=1, cval=1.0)


def read_code(level: np.ndarray, Hm: np.ndarray):
    """(page, pages, spec) of the layout code under homography ``Hm`` (page mm -> image), or None."""
    ox, oy = code_origin()
    offs = (np.arange(3) - 1) * 0.25 * CODE_MODULE  # 3x3 samples in each module's middle half

    dx, dy = (a.ravel() for a in np.meshgrid(offs, offs))
    cx = ox + (np.arange(CODE_COLUMNS) + 0.5) * CODE_MODULE

    def row(r: int) -> list[int]:
        xs = cx[:, None] + dx[None, :]  # (columns, 9)
        ys = oy + (r + 0.5) * CODE_MODULE + dy[None, :] + 0 * xs
        v = _sample(level, Hm, xs.ravel(), ys.ravel()).reshape(CODE_COLUMNS, -1).mean(axis=1)
        return [int(b) for b in v < 0.5]

    n = code_rows(row(0))
    if n is None:
        return None
    return decode_code([row(r) for r in range(1, n + 1)])


def locate(level: np.ndarray, name: str):
    """(homography page mm -> image, page number, pages, layout), or None when the image has no
    template marks. Raises :class:`TemplateError` for a template that cannot be read."""
    marks = find_marks(level)
    if len(marks) < 2:  # one ring round a dot may be anything's; two are a template's
        return None
    if len(marks) < 4:
        raise TemplateError(f"{name}: {len(marks)} of the template's 4 corner marks found; the page is cut off "
                            "or photographed too much at an angle (keep all four corners in the picture)")
    quad = _corners(marks, name)
    seen_paper = set()
    for paper, (w, h) in PAPERS.items():
        if (w, h) in seen_paper:
            continue
        seen_paper.add((w, h))
        page_pts = np.array(_mark_centres(w, h))
        for turn in range(4):  # the page may be upside down or on its side
            Hm = homography(page_pts, np.roll(quad, -turn, axis=0))
            got = None if Hm is None else read_code(level, Hm)
            if got is None:
                continue
            number, pages, spec = got
            try:
                lay = layout(spec)
            except Exception:  # noqa: BLE001 - a layout code that decodes to no template
                lay = None
            if lay is None or lay.size != (w, h) or len(lay.pages) != pages or not 0 <= number < pages:
                raise TemplateError(f"{name}: the layout code does not match a glyph2vec template")
            return Hm, number, pages, lay
    raise TemplateError(f"{name}: the layout code beside the top-left corner mark cannot be read (is it "
                        "covered, or out of focus?)")


def _mark_centres(w: float, h: float) -> list:
    from .template import MARGIN

    a = MARGIN + MARK / 2
    return [(a, a), (w - a, a), (w - a, h - a), (a, h - a)]


def resample_page(level: np.ndarray, Hm: np.ndarray, size: tuple, px_per_mm: float = READ_PX_PER_MM):
    """The page as if scanned square at ``px_per_mm`` (paper = 1)."""
    w, h = size
    W, H = int(round(w * px_per_mm)), int(round(h * px_per_mm))
    ys, xs = np.mgrid[0:H, 0:W].astype(np.float64)
    return _sample(level, Hm, (xs + 0.5) / px_per_mm, (ys + 0.5) / px_per_mm).reshape(H, W).astype(np.float32)


def cell_glyphs(page: np.ndarray, cells, px_per_mm: float = READ_PX_PER_MM):
    """Each cell's ink: ([(cell, Measured, cap pixels, baseline row, ink box in page mm)], empty cells, overrun
    cells). An ink
    component belongs to the cell whose writing area holds most of it (taken whole); one in no writing
    area (the label band, the margins) is left."""
    from scipy import ndimage

    ink = page < SCAN_INK
    lab, n = ndimage.label(ink, structure=np.ones((3, 3), bool))
    sizes = np.bincount(lab.ravel(), minlength=n + 1)
    k = px_per_mm
    areas = []
    owner_share = np.zeros((len(cells), n + 1))
    for i, c in enumerate(cells):
        r0, r1 = int(round(c.y * k)), int(round((c.y + c.height) * k))
        c0, c1 = int(round(c.x * k)), int(round((c.x + c.width) * k))
        areas.append((r0, r1, c0, c1))
        owner_share[i] = np.bincount(lab[r0:r1, c0:c1].ravel(), minlength=n + 1)
    owner_share[:, 0] = 0
    owner = np.where(owner_share.max(axis=0) > 0, owner_share.argmax(axis=0), -1)
    speck = sizes < SPECK_MM2 * k * k
    objects = ndimage.find_objects(lab)
    glyphs, empty, overruns = [], [], []
    fringe = max(1, int(round(FRINGE_MM * k)))
    for i, c in enumerate(cells):
        mine = [j for j in np.nonzero(owner == i)[0] if j > 0 and not speck[j]]
        if not mine:
            empty.append(c)
            continue
        r0, r1, c0, c1 = areas[i]
        boxes = [objects[j - 1] for j in mine]
        b = (min(s[0].start for s in boxes), max(s[0].stop for s in boxes),
             min(s[1].start for s in boxes), max(s[1].stop for s in boxes))
        over = OVERRUN_MM * k
        if b[0] < r0 - over or b[1] > r1 + over or b[2] < c0 - over or b[3] > c1 + over:
            overruns.append(c)
        # the frame: the writing area and whatever of the ink lies beyond it, a fringe round it
        f0, f1 = max(0, min(r0, b[0]) - 2 * fringe), min(page.shape[0], max(r1, b[1]) + 2 * fringe)
        g0, g1 = max(0, min(c0, b[2]) - 2 * fringe), min(page.shape[1], max(c1, b[3]) + 2 * fringe)
        member = np.isin(lab[f0:f1, g0:g1], mine)
        keep = ndimage.binary_dilation(member, iterations=fringe)
        gray = np.where(keep, page[f0:f1, g0:g1], 1.0).astype(np.float32)
        box = (b[0] - f0, b[1] - f0, b[2] - g0, b[3] - g0)
        m = Measured(gray, box, key_char(c.key), False)
        glyphs.append((c, m, c.cap * k, c.baseline * k - f0, tuple(v / k for v in b)))
    return glyphs, empty, overruns


def read_page(gray: np.ndarray, name: str) -> ReadPage | None:
    """A filled template page -> its cells' glyphs; None when the image holds no template marks (it is
    not a template). Raises :class:`TemplateError` for a template page that cannot be read."""
    level = paper_level(gray)
    found = locate(level, name)
    if found is None:
        return None
    Hm, number, _, lay = found
    page = resample_page(level, Hm, lay.size)
    cells = lay.pages[number].cells
    glyphs, empty, overruns = cell_glyphs(page, cells)
    return ReadPage(name, lay, number, tuple(glyphs), tuple(empty), tuple(overruns), page)


#: An image smaller than this on its shorter side is never read as a template page (unless asked to).
TEMPLATE_LEAST_SIDE = 400


def template_pages(paths: list, forced: bool = False) -> list[ReadPage] | None:
    """The inputs read as the pages of one filled template, in page order (any order given), or None
    when they are not one (an input named after a character, or a first image without corner marks),
    unless ``forced``: then each must be a template page. Raises :class:`TemplateError` for a page that
    cannot be read, pages of different templates, or a page given twice."""
    from .normalize import read_image

    if not paths or (not forced and not all(is_template_name(p) for p in paths)):
        return None
    first = read_image(paths[0])
    if not forced and min(first.shape) < TEMPLATE_LEAST_SIDE:
        return None
    got = read_page(first, str(paths[0]))
    if got is None:
        if forced:
            raise TemplateError(f"{paths[0]}: not a glyph2vec template page (no corner marks found)")
        return None
    pages = [got]
    for p in paths[1:]:
        rp = read_page(read_image(p), str(p))
        if rp is None:
            raise TemplateError(f"{p}: not a glyph2vec template page (no corner marks found), unlike {paths[0]}")
        pages.append(rp)
    return _in_order(pages)


def _in_order(pages: list[ReadPage]) -> list[ReadPage]:
    """Pages of one template in page order; refused when of several templates or one is given twice."""
    first = pages[0]
    by_number = {}
    for rp in pages:
        if rp.layout.spec != first.layout.spec:
            raise TemplateError(f"{rp.name}: a page of another template than {first.name} "
                                "(their layout codes differ)")
        if rp.number in by_number:
            raise TemplateError(f"{rp.name}: page {rp.number + 1} again (also {by_number[rp.number].name})")
        by_number[rp.number] = rp
    return [by_number[k] for k in sorted(by_number)]


def missing_pages(pages: list[ReadPage]) -> list[int]:
    """The page numbers (from 1) of the template that were not given."""
    have = {p.number for p in pages}
    return [k + 1 for k in range(len(pages[0].layout.pages)) if k not in have]


def placed(rp: ReadPage, most_detail: int = 1) -> list:
    """Each glyph of a read page on the canvas: [(cell, canvas, finer canvas or None)]."""
    out = []
    for cell, m, cap, base, _ in rp.glyphs:
        out.append((cell, place(m, cap, baseline_row=base), detail(m, cap, baseline_row=base, most=most_detail)))
    return out


def shrinks(rp: ReadPage) -> list[float]:
    """Each glyph of a read page (as :func:`placed` gives them): how much smaller than written the canvas
    holds it (:func:`glyph2vec.images.normalize.fit_shrink`; under 1 for ink deeper or higher than the
    canvas reaches, such as a long descender), so that its outline can be brought back to its written
    size and place."""
    return [fit_shrink(m, cap, baseline_row=base) for _, m, cap, base, _ in rp.glyphs]


def page_notes(rp: ReadPage) -> list[str]:
    """What a user is told of a read page: empty cells and ink over a border."""
    notes = []
    where = f"{rp.name} (page {rp.number + 1} of {len(rp.layout.pages)})"
    if rp.empty:
        labels = ", ".join(c.label for c in rp.empty[:12]) + (" ..." if len(rp.empty) > 12 else "")
        notes.append(f"{where}: {plural(len(rp.empty), 'empty cell')} left out: {labels}")
    for c in rp.overruns:
        notes.append(f"warning: {where}: the ink of {c.label!r} runs over its box; taken whole, at its written size")
    return notes


def is_template_name(path) -> bool:
    """Whether an input may be a template page: an image whose name names no character."""
    from ..files import char_from_filename

    return char_from_filename(Path(path)) is None
