"""The one coordinate convention shared by the dataset, the models and the writers.

Three spaces:

* **canvas** -- the model's ``64 x 64`` pixel image, row 0 at the top, black ink
  (0.0) on white paper (1.0).
* **field** -- the square ``[-1, 1]^2`` the curve parameters live in. ``x`` grows to
  the right, ``y`` grows *down* (like canvas rows). The canvas covers the square
  exactly: pixel ``(row r, column c)`` has its centre at
  ``x = (c + 0.5) / 32 - 1``, ``y = (r + 0.5) / 32 - 1``.
* **font units** -- ``y`` up, baseline at 0, ``UPM`` units per em.

Vertical metrics are fixed in field units: the baseline is the line
``y = BASELINE_Y`` (canvas row 48 of 64) and the cap height spans ``CAP_HEIGHT``
field units (36 of 64 pixels), so capitals run from row 12 to row 48, leaving 16
rows below the baseline for descenders (Q, J, lowercase) and 12 above the caps.
In font units, the cap height is ``CAP_HEIGHT_UNITS`` of ``UPM``.
Glyphs are centred horizontally on ``x = 0`` (the centre of their ink box).

The single y-flip between the field (y down) and font units (y up) is
:meth:`Convention.field_to_font`; everything else composes with it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

#: Version of this convention; stored in datasets and curves files.
CONVENTION_VERSION = 1


@dataclass(frozen=True)
class Convention:
    canvas: int = 64  # model input side in pixels
    baseline_y: float = 0.5  # field y of the baseline (canvas row 48 of 64)
    cap_height: float = 1.125  # field units from baseline to cap height (36 px of 64)
    upm: int = 1000  # font units per em of written fonts
    cap_height_units: int = 700  # cap height of written fonts, in font units
    x_height_units: int = 500  # x height of written fonts without an x (with one, measured from it)
    ascender_units: int = 800  # hhea/typo ascender of written fonts
    descender_units: int = -250  # hhea/typo descender of written fonts
    side_bearing_units: int = 60  # left and right side bearing added to the ink box
    margin: float = 1.0 / 32  # field units kept free at the canvas edge (one pixel)

    @property
    def units_per_field(self) -> float:
        """Font units per field unit in written fonts."""
        return self.cap_height_units / self.cap_height

    def field_to_font(self, units_per_field: float | None = None, x_shift: float = 0.0):
        """Affine ``(a, b, c, d, e, f)`` taking field (y down) to font units (y up).

        ``X = s * x + x_shift``, ``Y = s * (baseline_y - y)`` with
        ``s = units_per_field`` (default: the written fonts' scale). This is the
        only y-flip in glyph2vec.
        """
        s = self.units_per_field if units_per_field is None else units_per_field
        return (s, 0.0, 0.0, -s, x_shift, s * self.baseline_y)

    def font_to_field(self, units_per_field: float, x_centre: float):
        """Inverse of :meth:`field_to_font`: font units -> field, ``X = x_centre`` landing on ``x = 0``.

        ``x_centre`` is the ink-box centre for dataset glyphs (so they are centred) and
        the outline's ``x_shift`` when rendering a written glyph back onto its field.
        """
        k = 1.0 / units_per_field
        return (k, 0.0, 0.0, -k, -k * x_centre, self.baseline_y)


DEFAULT = Convention()


@lru_cache(maxsize=1)
def char_metrics_document() -> dict:
    """``char_metrics.json`` as it is: what the training fonts say of each character (written by
    ``tools/char_metrics.py``, ``tools/spacing.py``, ``tools/mark_metrics.py`` and ``tools/topology_prior.py``)."""
    text = (resources.files("glyph2vec") / "char_metrics.json").read_text(encoding="utf-8")
    return json.loads(text)


def char_metrics() -> dict:
    """Where each character sits in the training fonts, in cap heights (medians, ``char_metrics.json``):
    ``top`` and ``bottom`` of the ink above the baseline, ink ``width``, and the side bearings ``lsb`` /
    ``rsb``."""
    return char_metrics_document()["chars"]


@lru_cache(maxsize=1)
def glyph_metrics() -> dict:
    """:func:`char_metrics` and the punctuation and symbols of printable ASCII (``char_metrics.json``'s
    ``marks``, the same measures from the training fonts' outlines): where a glyph of any of them is placed
    and how it is spaced. The letters and digits alone tell a set of images its scale and baseline
    (:func:`char_metrics`): the marks' sizes differ too much from face to face."""
    doc = char_metrics_document()
    return {**doc.get("marks", {}), **doc["chars"]}
