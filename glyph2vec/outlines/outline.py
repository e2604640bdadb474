"""The fitted outline, the value every step and writer passes on: :class:`GlyphOutline` (a pen
recording in font units, its bounds, advance and the field's shift), and the one measure of a
recording's bounds."""

from __future__ import annotations

from dataclasses import dataclass

from fontTools.pens.boundsPen import BoundsPen


def recording_bounds(recording) -> tuple | None:
    """(xMin, yMin, xMax, yMax) of a pen recording's outline (fontTools' BoundsPen), None when it has none:
    the one measure of an outline's bounds."""
    from fontTools.pens.recordingPen import replayRecording

    bp = BoundsPen(None)
    replayRecording(recording, bp)
    return bp.bounds


@dataclass(frozen=True)
class GlyphOutline:
    """A fitted outline in font units (y up), TrueType orientation, no overlaps."""

    recording: tuple  # RecordingPen value
    bounds: tuple | None  # (xMin, yMin, xMax, yMax) or None when empty
    advance: int
    x_shift: float = 0.0  # X = units_per_field * x + x_shift maps the field onto this outline

    def draw(self, pen) -> None:
        from fontTools.pens.recordingPen import replayRecording

        replayRecording(self.recording, pen)

    @classmethod
    def from_recording(cls, recording, advance: int, x_shift: float = 0.0) -> "GlyphOutline":
        """The outline of a pen recording, its bounds measured (:func:`recording_bounds`); a recording
        with no outline gives an empty glyph (no contours, no bounds)."""
        bounds = recording_bounds(recording) if recording else None
        return cls(tuple(recording) if bounds else (), bounds, advance, x_shift)

    def scaled(self, factor: float) -> "GlyphOutline":
        """The outline ``factor`` times as large about its ink's left edge on the baseline (its side
        bearings kept, its points on whole units): a glyph drawn smaller on the canvas than it was written
        (a descender deeper than the canvas holds) brought back to its written size and place."""
        if factor == 1.0 or self.bounds is None:
            return self
        x0 = self.bounds[0]
        def scale(pt):  # a TrueType contour of off-curve points only ends its qCurveTo with None
            return None if pt is None else (round(x0 + (pt[0] - x0) * factor), round(pt[1] * factor))

        rec = tuple((op, tuple(scale(pt) for pt in args)) for op, args in self.recording)
        bounds = recording_bounds(rec)
        right = self.advance - self.bounds[2]
        return GlyphOutline(rec, bounds, int(round(bounds[2] + right)), x0 + (self.x_shift - x0) * factor)
