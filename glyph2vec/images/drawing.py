"""How a reference letter is drawn, read from its ink before a model sees it (the models know solid
letters only): solid; an outline (hollow) letter, a line drawn round its shape; an inline letter, a
white line running inside its strokes; or a stencil, its strokes cut into pieces.

The ink (dark pixels) and the paper are cut into regions, and each region's depth is how many lines
of ink lie between it and the paper outside the letter. A solid letter has as many enclosed paper
regions as it has counters (:data:`MOST_COUNTERS`); an outline letter has one more for every stroke
its line goes round, and those regions, at odd depth, are the letter itself (:func:`filled`). numpy
and scipy only.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from .normalize import INK_THRESHOLD, ink_box, ink_mask


class Style(enum.Enum):
    SOLID = "solid"
    OUTLINE = "outline (hollow)"
    INLINE = "inline"
    STENCIL = "stencil"


#: The most counters (enclosed holes) a solid letter has across the training fonts' designs (a two-storey
#: ``g``, a closed ``4``); characters not listed have none.
MOST_COUNTERS = {**{c: 1 for c in "ADOPQRabdeopq0469@"}, **{c: 2 for c in "B8g%&"}}
#: The most pieces a solid letter is drawn in (a dot, a detached tail); characters not listed have one.
MOST_PIECES = {**{c: 2 for c in "ijkKQ:;!?=\"%"}}
#: For a letter of unknown character: the most of either any letter has.
ANY_COUNTERS, ANY_PIECES = 2, 2
#: Regions (ink pieces, enclosed paper) smaller than this share of the ink's area are specks.
SPECK = 0.01
#: Ink pieces at least this share of the ink's area count as pieces of a stencil letter.
STENCIL_PIECE = 0.08
#: An outline letter's line is at most this share of its ink height wide ...
LINE_MOST = 0.09
#: ... and the regions it goes round (the letter's strokes) at least this many times as wide as it; no
#: piece of its ink is wider than LINE_SPREAD lines.
BODY_LEAST = 1.6
LINE_SPREAD = 1.5
#: An ink height (pixels) below which a letter in thin pieces may be an outline face whose hairline broke
#: apart, rather than a stencil.
LEAST_OUTLINE_PX = 100
#: An inline's white line is at most this share of the ink's widest stroke and runs along at least this
#: share of the ink height.
INLINE_WIDTH, INLINE_LENGTH = 0.6, 1.0


@dataclass(frozen=True)
class Drawing:
    """What a reference's ink shows; widths are shares of its ink height."""

    style: Style
    line: float = 0.0  # an outline letter's line width (0 for the others)
    pieces: int = 1  # ink pieces that are not specks
    holes: int = 0  # enclosed paper regions that are not specks
    height: float = 0.0  # the ink's height, pixels (set for a stencil)

    @property
    def maybe_small_outline(self) -> bool:
        """A stencil reading whose pieces are all as thin as an outline face's line, in an image too small
        to tell (a hairline contour breaks apart on a small canvas)."""
        return self.style is Style.STENCIL and self.line > 0 and self.height < LEAST_OUTLINE_PX

    def describe(self) -> str:
        if self.style is Style.OUTLINE:
            return f"an outline (hollow) letter, its line {100 * self.line:.1f}% of its height wide"
        if self.style is Style.INLINE:
            return "an inline letter (a white line runs inside or around its strokes)"
        if self.maybe_small_outline:
            return (f"a letter in {self.pieces} pieces as thin as lines: it may be an outline (hollow) face drawn "
                    f"too small to read ({self.height:.0f} px tall; give it {LEAST_OUTLINE_PX} px or more)")
        if self.style is Style.STENCIL:
            return f"a stencil letter (its strokes are cut into {self.pieces} pieces)"
        return "a solid letter"


@dataclass(frozen=True)
class _Regions:
    ink: np.ndarray  # (H, W) int: ink pieces 1..n, 0 paper
    paper: np.ndarray  # (H, W) int: paper regions 1..m, 0 ink; the outside is region 1's label at [0, 0]
    depth: dict  # paper label -> lines of ink between it and the outside (the outside: 0)


def _regions(ink: np.ndarray) -> _Regions:
    from scipy import ndimage

    ink = np.pad(ink, 2)
    pieces = ndimage.label(ink, structure=np.ones((3, 3), bool))[0]  # ink 8-connected, paper 4-connected
    paper = ndimage.label(~ink)[0]
    touches = {}  # ink piece -> the paper regions beside it
    for k, sl in enumerate(ndimage.find_objects(pieces), 1):
        sl = tuple(slice(max(s.start - 1, 0), s.stop + 1) for s in sl)
        beside = ndimage.binary_dilation(pieces[sl] == k, structure=np.ones((3, 3), bool))
        touches[k] = set(np.unique(paper[sl][beside])) - {0}
    depth, frontier, level = {int(paper[0, 0]): 0}, {int(paper[0, 0])}, 0
    while frontier:  # breadth first: across one line of ink at a time
        level += 1
        crossed = {k for k, regions in touches.items() if regions & frontier}
        frontier = {r for k in crossed for r in touches[k]} - set(depth)
        depth.update({int(r): level for r in frontier})
    return _Regions(pieces, paper, depth)


def _width(mask: np.ndarray) -> float:
    """A region's stroke width in pixels: twice its distance transform's median along its skeleton."""
    from scipy import ndimage
    from skimage.morphology import skeletonize

    if not mask.any():
        return 0.0
    dt = ndimage.distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
    skel = skeletonize(mask)
    return float(2.0 * np.median(dt[skel])) if skel.any() else float(2.0 * dt.max())


def read_drawing(gray: np.ndarray, char: str | None = None) -> Drawing:
    """The style of a reference image (paper = 1), knowing its character when ``char`` is given."""
    ink = ink_mask(gray, INK_THRESHOLD)
    if not ink.any():
        return Drawing(Style.SOLID)
    r0, r1, _, _ = ink_box(ink)
    height = float(r1 - r0)
    r = _regions(ink)
    area = float(ink.sum())
    sizes = np.bincount(r.ink.ravel())[1:]
    big = int((sizes >= STENCIL_PIECE * area).sum())
    paper_sizes = np.bincount(r.paper.ravel())
    enclosed = [k for k, d in r.depth.items() if d >= 1 and paper_sizes[k] >= SPECK * area]
    counters = ANY_COUNTERS if char is None else MOST_COUNTERS.get(char, 0)
    pieces = ANY_PIECES if char is None else MOST_PIECES.get(char, 1)
    if len(enclosed) > counters:
        line = _width(r.ink > 0)
        inside = np.isin(r.paper, [k for k in enclosed if r.depth[k] % 2 == 1])
        body = _width(inside)
        # every piece of ink a line (a solid letter inside a contour line is no outline letter)
        widest_piece = max(_width(r.ink == k) for k in np.nonzero(sizes >= STENCIL_PIECE * area)[0] + 1)
        if line <= LINE_MOST * height and widest_piece <= LINE_SPREAD * line and body >= BODY_LEAST * line:
            return Drawing(Style.OUTLINE, line / height, big, len(enclosed))
        for k in enclosed:  # a white line along the strokes, inside them or between them and a contour
            w = _width(r.paper == k)
            if w <= INLINE_WIDTH * widest_piece and paper_sizes[k] / max(w, 1.0) >= INLINE_LENGTH * height:
                return Drawing(Style.INLINE, 0.0, big, len(enclosed))
    if big > pieces:  # pieces as thin as an outline face's line: a hairline contour broken apart (drawn small)
        widest = max(_width(r.ink == k) for k in np.nonzero(sizes >= STENCIL_PIECE * area)[0] + 1)
        return Drawing(Style.STENCIL, widest / height if widest <= LINE_MOST * height else 0.0, big,
                       len(enclosed), height)
    return Drawing(Style.SOLID, 0.0, big, len(enclosed))


def filled(gray: np.ndarray, drawing: Drawing) -> np.ndarray:
    """An outline letter as the solid letter its line goes round (paper = 1, the same size): the paper
    regions at odd depth, grown by half the line into it (the line's middle is the letter's edge)."""
    from scipy import ndimage

    ink = ink_mask(gray, INK_THRESHOLD)
    r = _regions(ink)
    odd = np.isin(r.paper, [k for k, d in r.depth.items() if d % 2 == 1])[2:-2, 2:-2]
    r0, r1, _, _ = ink_box(ink)
    half = 0.5 * drawing.line * (r1 - r0)
    near = ndimage.distance_transform_edt(~odd) <= half
    solid = odd | (near & ink)
    return np.where(solid, 0.0, 1.0).astype(np.float32)


def line_units(drawing: Drawing, char: str | None, convention=None) -> float:
    """An outline letter's line width in the written font's units: its share of the ink height times the
    letter's height there (``char_metrics``: where the letter's ink sits in the training fonts; a letter
    of unknown character is taken cap-height tall)."""
    from ..shapes.convention import DEFAULT, char_metrics

    convention = convention or DEFAULT
    m = char_metrics().get(char) if char else None
    height = (m["top"] - m["bottom"]) if m and "top" in m else 1.0
    return drawing.line * height * convention.cap_height_units
