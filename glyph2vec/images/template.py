"""Handwriting templates: the page a user prints, fills in and photographs (``glyph2vec template``), as
pure geometry in millimetres (y down), drawn as PDF, PNG or SVG.

A page holds, in reading order, one cell per character and sample (a ligature's cell two wide): a light
box, its label in small type above a writing area that spans the canvas the models read and room for
descenders (from :data:`WRITE_BELOW` caps under the baseline to :data:`WRITE_ABOVE` caps over it), and guide lines
for the baseline, x height, cap height and descender. The printed box, labels and lines are lighter
than :data:`PRINT_DARKEST` so that reading drops them with the paper. Four corner marks (a ring round a
dot, as a QR code's) and a *layout code* make a page readable from a photograph: the code, a grid of
modules beside the top-left mark, carries the template's whole specification (characters, samples,
ligatures, paper, cell) and the page's number, under a CRC-32, so that a filled page names its own
cells (:mod:`glyph2vec.images.scan`).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

from ..charsets import glyph_key, parse_entries, parse_ligatures, unknown_set_name
from ..errors import InputError
from ..shapes.convention import DEFAULT, Convention

#: Paper sizes, (width, height) in mm.
PAPERS = {"a4": (210.0, 297.0), "letter": (215.9, 279.4)}
#: Page edge to the corner marks' outer edge, mm.
MARGIN = 10.0
#: Corner mark side, mm: a ring of MARK_MODULES modules round a dot of 3 (the QR finder's 7-5-3).
MARK = 7.0
MARK_MODULES = 7
#: Layout code: its modules' side, mm; modules a row; its place right of the top-left mark.
CODE_MODULE = 1.2
CODE_COLUMNS = 64
CODE_GAP = 6.0  # mm between the top-left mark and the code
#: The code's first row: a magic number (16 bits), then its data rows (8 bits) and their check (8 bits).
CODE_MAGIC = 0x4732
ROWS_CHECK = 0xA5
#: Writing area of a cell, in cap heights over the baseline: the models' canvas (1.333).
WRITE_ABOVE = (1.0 + DEFAULT.baseline_y) / DEFAULT.cap_height
#: ... and under it, by the layout's geometry (its code's ``g2vN``): 1, the models' canvas (0.444, which
#: a written descender overran); 2, room for the corpus's deepest descenders: the deepest of g j p q y
#: reaches 0.313 cap heights in the median training font, 0.525 in the 99th percentile, and 0.6 holds
#: 99.4% of them (tools/descender_depth.py). The cap height is the same in both (a taller cell).
WRITE_BELOW = {1: (1.0 - DEFAULT.baseline_y) / DEFAULT.cap_height, 2: 0.6}
#: The geometry new templates are printed with; every geometry of WRITE_BELOW is read.
GEOMETRY = 2
#: Label band above each writing area, mm, and its type size, mm.
LABEL = 4.5
LABEL_TYPE = 3.0
#: Space between cells, mm.
CELL_GAP = 2.0
#: Space between the marks and the code and the first row of cells (room for the instructions), mm.
HEADER = 9.0
#: Gray levels of what is printed (0 black, 1 paper): reading takes ink darker than PRINT_DARKEST only.
BOX_GRAY, GUIDE_GRAY, LABEL_GRAY, TITLE_GRAY = 0.72, 0.80, 0.62, 0.55
PRINT_DARKEST = min(BOX_GRAY, GUIDE_GRAY, LABEL_GRAY, TITLE_GRAY)
#: Line widths, mm.
BOX_LINE, GUIDE_LINE = 0.25, 0.2
#: The baseline, the line a writer sits each letter on: three guides wide, as dark as the labels (still
#: lighter than any ink the reader takes: PRINT_DARKEST).
BASELINE_LINE, BASELINE_GRAY = 3 * GUIDE_LINE, LABEL_GRAY
#: Default and least writing-area side, mm.
DEFAULT_CELL, LEAST_CELL = 20.0, 10.0
#: Output formats of a template.
TEMPLATE_FORMATS = ("pdf", "png", "svg")
#: PNG resolution, dots per inch.
PNG_DPI = 300
MM_PER_INCH = 25.4


class TemplateError(InputError):
    """A template cannot be made as asked, or a page cannot be read as one."""


@dataclass(frozen=True)
class TemplateSpec:
    """What a template is made of: everything its layout code carries (besides the page's number)."""

    chars: str = "alnum"  # the characters, as --chars takes them (set names, {fi}, f_i)
    samples: int = 1  # cells a character (the second and later become alternates)
    ligatures: str = ""  # ligatures, space separated ("fi fl"), one cell each
    paper: str = "a4"  # a key of PAPERS
    cell: float = DEFAULT_CELL  # writing-area width, mm (its height: the cap height's share of it, WRITE_*)
    geometry: int = GEOMETRY  # how far under the baseline its cells reach (a key of WRITE_BELOW)

    def text(self) -> str:
        return "|".join([f"g2v{self.geometry}", self.chars, str(self.samples), self.ligatures, self.paper,
                         f"{self.cell:g}"])

    @classmethod
    def from_text(cls, text: str) -> "TemplateSpec":
        parts = text.split("|")
        tags = {f"g2v{g}": g for g in WRITE_BELOW}
        if len(parts) != 6 or parts[0] not in tags:
            raise ValueError("not a glyph2vec layout")
        return cls(parts[1], int(parts[2]), parts[3], parts[4], float(parts[5]), tags[parts[0]])


@dataclass(frozen=True)
class Cell:
    """One cell of a page, mm (y down)."""

    key: str  # the glyph key it is for ('a', 'a 1', 'fi')
    label: str  # what its label prints
    row: int
    column: int
    x: float  # the writing area's left edge
    y: float  # the writing area's top edge
    width: float
    height: float
    cap: float  # cap height, mm

    @property
    def baseline(self) -> float:
        return self.y + WRITE_ABOVE * self.cap

    def guide(self, caps: float) -> float:
        """The y of a guide line ``caps`` cap heights over the baseline."""
        return self.baseline - caps * self.cap


@dataclass(frozen=True)
class Page:
    number: int  # from 0
    cells: tuple


@dataclass(frozen=True)
class Layout:
    spec: TemplateSpec
    size: tuple  # paper (width, height), mm
    pages: tuple  # Page

    def mark_centres(self) -> list[tuple[float, float]]:
        """The corner marks' centres, mm: top-left, top-right, bottom-right, bottom-left."""
        w, h = self.size
        a, b = MARGIN + MARK / 2, MARK / 2 + MARGIN
        return [(a, a), (w - b, a), (w - b, h - b), (a, h - b)]


def guide_lines(convention: Convention = DEFAULT) -> dict[str, float]:
    """The guide lines, cap heights over the baseline."""
    c = convention
    return {"cap height": 1.0, "x height": c.x_height_units / c.cap_height_units, "baseline": 0.0,
            "descender": c.descender_units / c.cap_height_units}


def _label(key: str) -> str:
    from ..charsets import key_sample, key_text

    text, sample = key_text(key), key_sample(key)
    return text + (f" ({sample + 1})" if sample else "")


def layout(spec: TemplateSpec) -> Layout:
    """The cells of every page: each character ``samples`` times (the whole set, then again), then the
    ligatures, in reading order; as many pages as they take. Raises :class:`TemplateError`."""
    if spec.paper not in PAPERS:
        raise TemplateError(f"--paper {spec.paper!r}: use one of {', '.join(PAPERS)}")
    if spec.samples < 1:
        raise TemplateError(f"--samples {spec.samples}: at least 1")
    if spec.geometry not in WRITE_BELOW:
        raise TemplateError(f"a layout of geometry {spec.geometry}: this version reads {sorted(WRITE_BELOW)}")
    w, h = PAPERS[spec.paper]
    room = w - 2 * MARGIN
    if not LEAST_CELL <= spec.cell <= (room - CELL_GAP) / 2:
        raise TemplateError(f"--cell {spec.cell:g}: between {LEAST_CELL:g} and {(room - CELL_GAP) / 2:g} mm "
                            f"on {spec.paper}")
    texts = parse_entries(spec.chars)
    if any(texts.count(t) > 1 for t in texts):
        unknown_set_name(spec.chars)
        raise TemplateError(f"--chars {spec.chars!r}: a character named twice (use --samples for several samples)")
    ligs = parse_ligatures(spec.ligatures) if spec.ligatures.strip() else []
    clash = [t for t in ligs if t in texts]
    if clash:
        raise TemplateError(f"--ligatures {clash[0]!r} is in --chars already")
    keys = [glyph_key(t, s) for s in range(spec.samples) for t in texts] + ligs
    cap = spec.cell / (WRITE_ABOVE + WRITE_BELOW[1])  # the cap height of every geometry
    height = cap * (WRITE_ABOVE + WRITE_BELOW[spec.geometry])
    pitch_x, pitch_y = spec.cell + CELL_GAP, LABEL + height + CELL_GAP
    columns = int((room + CELL_GAP) // pitch_x)
    code_height = len(code_bits(spec, 99, 99)) * CODE_MODULE  # (the page numbers' digits: at most)
    top = MARGIN + max(MARK, code_height) + HEADER
    bottom = h - MARGIN - MARK - CELL_GAP
    rows = int((bottom - top + CELL_GAP) // pitch_y)
    left = MARGIN + (room - (columns * pitch_x - CELL_GAP)) / 2
    pages, cells, r, c = [], [], 0, 0
    for key in keys:
        span = 2 if len(key.split(" ")[0]) > 1 else 1
        if c + span > columns:
            r, c = r + 1, 0
        if r >= rows:
            pages.append(Page(len(pages), tuple(cells)))
            cells, r, c = [], 0, 0
        width = span * spec.cell + (span - 1) * CELL_GAP
        cells.append(Cell(key, _label(key), r, c, left + c * pitch_x, top + r * pitch_y + LABEL, width, height, cap))
        c += span
    pages.append(Page(len(pages), tuple(cells)))
    return Layout(spec, (w, h), tuple(pages))


# --------------------------------------------------------------------------- the layout code


def code_bits(spec: TemplateSpec, page: int, pages: int) -> list[list[int]]:
    """The layout code's modules (1 = dark), rows of CODE_COLUMNS: a header row, then the data
    (flag byte, the payload, zlib-compressed when shorter, and its CRC-32)."""
    payload = f"{page}|{pages}|{spec.text()}".encode("utf-8")
    packed = zlib.compress(payload, 9)
    data = (b"\x01" + packed) if len(packed) < len(payload) else (b"\x00" + payload)
    data += zlib.crc32(data).to_bytes(4, "big")
    bits = [(byte >> (7 - i)) & 1 for byte in data for i in range(8)]
    n_rows = -(-len(bits) // CODE_COLUMNS)
    if n_rows > 255:
        raise TemplateError("the template's characters are too many for its layout code")
    bits += [0] * (n_rows * CODE_COLUMNS - len(bits))
    head = [(CODE_MAGIC >> (15 - i)) & 1 for i in range(16)] + [(n_rows >> (7 - i)) & 1 for i in range(8)]
    head += [((n_rows ^ ROWS_CHECK) >> (7 - i)) & 1 for i in range(8)]
    head += [i % 2 for i in range(CODE_COLUMNS - len(head))]  # alternating: a timing row
    return [head] + [bits[i:i + CODE_COLUMNS] for i in range(0, len(bits), CODE_COLUMNS)]


def code_origin() -> tuple[float, float]:
    """The code's top-left corner, mm."""
    return MARGIN + MARK + CODE_GAP, MARGIN


def code_rows(head: list[int]) -> int | None:
    """The data rows a header row announces, or None when it is not a glyph2vec code's header."""
    def num(bits):
        return int("".join(map(str, bits)), 2)

    if num(head[:16]) != CODE_MAGIC:
        return None
    rows, check = num(head[16:24]), num(head[24:32])
    return rows if rows ^ ROWS_CHECK == check and rows > 0 else None


def decode_code(rows: list[list[int]]) -> tuple[int, int, TemplateSpec] | None:
    """Data rows read off a page -> (page, pages, spec), or None when the CRC or the layout fails."""
    bits = [b for r in rows for b in r]
    data = bytes(int("".join(map(str, bits[i:i + 8])), 2) for i in range(0, len(bits) - 7, 8))
    for end in range(len(data), 4, -1):  # the padding is zero bits after the CRC
        body, crc = data[:end - 4], data[end - 4:end]
        if zlib.crc32(body).to_bytes(4, "big") == crc and data[end:].strip(b"\x00") == b"":
            try:
                text = zlib.decompress(body[1:]) if body[:1] == b"\x01" else body[1:]
                page, pages, spec = text.decode("utf-8").split("|", 2)
                return int(page), int(pages), TemplateSpec.from_text(spec)
            except (ValueError, zlib.error, UnicodeDecodeError):
                return None
    return None


# --------------------------------------------------------------------------- drawing
#
# A page is drawn onto a *page sink* (as fontTools draws a glyph onto a pen): ``fill`` a box, stroke a
# ``box`` or a ``line``, set ``text``; mm, y down, ``gray`` 0 black ... 1 paper. The PDF, SVG and PNG
# writers are sinks.


def draw_page(layout_: Layout, page: Page, sink) -> None:
    """Everything page ``page`` prints, onto ``sink``."""
    u = MARK / MARK_MODULES
    for cx, cy in layout_.mark_centres():
        x0, y0 = cx - MARK / 2, cy - MARK / 2
        sink.fill(x0, y0, MARK, MARK, 0.0)
        sink.fill(x0 + u, y0 + u, MARK - 2 * u, MARK - 2 * u, 1.0)
        sink.fill(x0 + 2 * u, y0 + 2 * u, MARK - 4 * u, MARK - 4 * u, 0.0)
    ox, oy = code_origin()
    for r, bits in enumerate(code_bits(layout_.spec, page.number, len(layout_.pages))):
        for c, b in enumerate(bits):
            if b:
                sink.fill(ox + c * CODE_MODULE, oy + r * CODE_MODULE, CODE_MODULE, CODE_MODULE, 0.0)
    title_x = ox + CODE_COLUMNS * CODE_MODULE + CODE_GAP
    sink.text(title_x, MARGIN + 3.0, 2.6, TITLE_GRAY, "glyph2vec template")
    sink.text(title_x, MARGIN + 6.6, 2.6, TITLE_GRAY, f"page {page.number + 1} of {len(layout_.pages)}")
    first = min((c.y - LABEL for c in page.cells), default=MARGIN + MARK + HEADER)
    sink.text(ox, first - 2.5, 2.3, TITLE_GRAY, "Write each character in its box in dark ink, sitting on the thick "
              "line; keep the four corner marks in the picture.")
    guides = guide_lines()
    for cell in page.cells:
        sink.box(cell.x, cell.y - LABEL, cell.width, cell.height + LABEL, BOX_GRAY, BOX_LINE)
        sink.text(cell.x + 1.0, cell.y - 1.0, LABEL_TYPE, LABEL_GRAY, cell.label)
        for name, caps in guides.items():
            y = cell.guide(caps)
            if name == "baseline":  # the line to write on: clearly heavier and darker than the other guides
                sink.line(cell.x, y, cell.x + cell.width, y, BASELINE_GRAY, BASELINE_LINE)
            else:
                sink.line(cell.x, y, cell.x + cell.width, y, GUIDE_GRAY, GUIDE_LINE)


#: Type size of the sinks' text: the em, as a multiple of the size asked (cap-to-descender, mm).
EM_PER_SIZE = 1.4


class PdfPage:
    """A page sink writing a PDF content stream (points, y up)."""

    def __init__(self, height: float):
        self.h, self.pt, self.ops = height, 72.0 / MM_PER_INCH, []

    def _y(self, y: float) -> float:
        return (self.h - y) * self.pt

    def fill(self, x, y, w, h, gray):
        k = self.pt
        self.ops.append(f"{gray:.3f} g {x * k:.2f} {self._y(y + h):.2f} {w * k:.2f} {h * k:.2f} re f")

    def box(self, x, y, w, h, gray, width):
        k = self.pt
        self.ops.append(f"{gray:.3f} G {width * k:.2f} w {x * k:.2f} {self._y(y + h):.2f} {w * k:.2f} {h * k:.2f} re S")

    def line(self, x0, y0, x1, y1, gray, width):
        k = self.pt
        self.ops.append(f"{gray:.3f} G {width * k:.2f} w {x0 * k:.2f} {self._y(y0):.2f} m {x1 * k:.2f} "
                        f"{self._y(y1):.2f} l S")

    def text(self, x, y, size, gray, text):
        raw = text.encode("latin-1", "replace").decode("latin-1")
        raw = raw.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)")
        self.ops.append(f"BT /F1 {size * EM_PER_SIZE * self.pt:.2f} Tf {gray:.3f} g {x * self.pt:.2f} "
                        f"{self._y(y):.2f} Td ({raw}) Tj ET")

    def stream(self) -> bytes:
        return "\n".join(self.ops).encode("latin-1")


def pdf_bytes(layout_: Layout) -> bytes:
    """The template as a PDF, one page per page, vector (Helvetica for the type)."""
    w, h = layout_.size
    pt = 72.0 / MM_PER_INCH
    streams = []
    for page in layout_.pages:
        sink = PdfPage(h)
        draw_page(layout_, page, sink)
        streams.append(sink.stream())
    n = len(streams)
    objects = [b"<< /Type /Catalog /Pages 2 0 R >>",
               f"<< /Type /Pages /Kids [{' '.join(f'{4 + 2 * i} 0 R' for i in range(n))}] /Count {n} >>".encode(),
               b"<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica /Encoding /WinAnsiEncoding >>"]
    for i, stream in enumerate(streams):
        objects.append(f"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {w * pt:.2f} {h * pt:.2f}] "
                       f"/Resources << /Font << /F1 3 0 R >> >> /Contents {5 + 2 * i} 0 R >>".encode())
        objects.append(f"<< /Length {len(stream)} >>\nstream\n".encode() + stream + b"\nendstream")
    out = bytearray(b"%PDF-1.4\n")
    offsets = []
    for k, obj in enumerate(objects, 1):
        offsets.append(len(out))
        out += f"{k} 0 obj\n".encode() + obj + b"\nendobj\n"
    xref = len(out)
    out += f"xref\n0 {len(objects) + 1}\n0000000000 65535 f \n".encode()
    out += b"".join(f"{o:010d} 00000 n \n".encode() for o in offsets)
    out += f"trailer\n<< /Size {len(objects) + 1} /Root 1 0 R >>\nstartxref\n{xref}\n%%EOF\n".encode()
    return bytes(out)


class SvgPage:
    """A page sink writing SVG elements (mm, y down)."""

    def __init__(self):
        self.parts = []

    @staticmethod
    def _colour(gray: float) -> str:
        return "#" + f"{int(round(gray * 255)):02x}" * 3

    def fill(self, x, y, w, h, gray):
        self.parts.append(f'<rect x="{x:.3f}" y="{y:.3f}" width="{w:.3f}" height="{h:.3f}" fill="{self._colour(gray)}"/>')

    def box(self, x, y, w, h, gray, width):
        self.parts.append(f'<rect x="{x:.3f}" y="{y:.3f}" width="{w:.3f}" height="{h:.3f}" fill="none" '
                          f'stroke="{self._colour(gray)}" stroke-width="{width}"/>')

    def line(self, x0, y0, x1, y1, gray, width):
        self.parts.append(f'<line x1="{x0:.3f}" y1="{y0:.3f}" x2="{x1:.3f}" y2="{y1:.3f}" '
                          f'stroke="{self._colour(gray)}" stroke-width="{width}"/>')

    def text(self, x, y, size, gray, text):
        from xml.sax.saxutils import escape

        self.parts.append(f'<text x="{x:.3f}" y="{y:.3f}" font-family="Helvetica, Arial, sans-serif" '
                          f'font-size="{size * EM_PER_SIZE:.2f}" fill="{self._colour(gray)}">{escape(text)}</text>')


def svg_text(layout_: Layout, page: Page) -> str:
    """One page as an SVG document (mm)."""
    w, h = layout_.size
    sink = SvgPage()
    draw_page(layout_, page, sink)
    head = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}mm" height="{h}mm" viewBox="0 0 {w} {h}">',
            f'<rect width="{w}" height="{h}" fill="#fff"/>']
    return "\n".join(head + sink.parts + ["</svg>"]) + "\n"


class ImagePage:
    """A page sink drawing onto an 8-bit gray PIL image at ``dpi``."""

    def __init__(self, size: tuple, dpi: float):
        from PIL import Image, ImageDraw

        self.k = dpi / MM_PER_INCH
        self.image = Image.new("L", (int(round(size[0] * self.k)), int(round(size[1] * self.k))), 255)
        self.draw = ImageDraw.Draw(self.image)
        self.fonts = {}

    def _width(self, width: float) -> int:
        return max(1, int(round(width * self.k)))

    def fill(self, x, y, w, h, gray):
        k = self.k
        self.draw.rectangle([x * k, y * k, (x + w) * k - 1, (y + h) * k - 1], fill=int(round(gray * 255)))

    def box(self, x, y, w, h, gray, width):
        k = self.k
        self.draw.rectangle([x * k, y * k, (x + w) * k, (y + h) * k], outline=int(round(gray * 255)),
                            width=self._width(width))

    def line(self, x0, y0, x1, y1, gray, width):
        k = self.k
        self.draw.line([x0 * k, y0 * k, x1 * k, y1 * k], fill=int(round(gray * 255)), width=self._width(width))

    def text(self, x, y, size, gray, text):
        from PIL import ImageFont

        px = max(6, int(round(size * EM_PER_SIZE * self.k)))
        if px not in self.fonts:
            self.fonts[px] = ImageFont.load_default(size=px)
        self.draw.text((x * self.k, y * self.k), text, fill=int(round(gray * 255)), font=self.fonts[px], anchor="ls")


def page_image(layout_: Layout, page: Page, dpi: float = PNG_DPI):
    """One page as an 8-bit gray PIL image at ``dpi``."""
    sink = ImagePage(layout_.size, dpi)
    draw_page(layout_, page, sink)
    return sink.image


def template_files(spec: TemplateSpec, path, fmt: str) -> dict:
    """{path: bytes} of a template: one PDF of every page, or one PNG or SVG a page (``name-2.png`` for
    the second page of several)."""
    from pathlib import Path

    from ..files import png_bytes

    import numpy as np

    path = Path(path)
    lay = layout(spec)
    if fmt == "pdf":
        return {path: pdf_bytes(lay)}
    out = {}
    for page in lay.pages:
        target = path if len(lay.pages) == 1 else path.with_name(f"{path.stem}-{page.number + 1}{path.suffix}")
        if fmt == "svg":
            out[target] = svg_text(lay, page).encode("utf-8")
        else:
            out[target] = png_bytes(np.asarray(page_image(lay, page)))
    return out
