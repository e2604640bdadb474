"""The outline policy by source, named once: how a field becomes an outline (:class:`OutlineSettings`),
and the measured defaults for a model's own curves (:data:`CURVES`) and for a field that follows an
image (:data:`FOLLOWED`). Plain Python: the command line reads these defaults without numpy or torch."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from ..errors import ConfigError

#: Contours enclosing less than this many square font units are specks and dropped.
DEFAULT_SPECK_AREA = 100.0

#: Outline settings by source, named once. ``FOLLOWED``: a field that follows an input image
#: (vectorize's default), chosen by measurement (BENCHMARKS.md, "Measured choices").
FOLLOWED = dict(tolerance=6.0, corner_angle=55.0, clean_radius=8.0, spur_radius=4.0, smooth=8.0)

#: The pitch (field units) of the field FOLLOWED was chosen on: a 64x64 image followed 4x finer.
FOLLOWED_PITCH = 2.0 / 256

#: ``CURVES``: a model's own curves (style-transfer, export, reconstruct, interpolate, vectorize
#: --no-follow). The decoder's seams (steps, notches and spurs where primitives meet) are about one
#: 64x64 canvas pixel (19 font units) across, a scale below which the model can say nothing of the
#: shape: notches up to 24 units are closed, spurs up to 16 opened, the outline smoothed over 16 and
#: fitted within 20, so the fit cannot follow a seam; corners at 55 degrees keep the real ones (a V's
#: apex: tests/test_generated.py) while a seam's kink (40-55 degrees over chords of 36 units) is smoothed
#: into its curve; at 40 a bowl came out faceted at 300 px. Measured in BENCHMARKS.md
#: ("Generated outlines") and TRAINING_NOTES.md ("Seams of generated glyphs"). A hole under
#: ``hole_area`` (1000 square units, a square 1.6 canvas pixels across) is a seam where primitives
#: failed to meet, wider than the closing disk (a 4's stroke pierced beside its counter); a font's
#: counter is rarely that small (62 characters of the 207 val fonts and every 6th train font, 595 in
#: all, at cap 700: 40 fonts have a contour under 1000, mostly textured display faces and pieces of
#: overlapping contours).
CURVES = dict(tolerance=20.0, corner_angle=55.0, clean_radius=12.0, spur_radius=8.0, smooth=16.0,
              hole_area=1000.0)

#: Degrees an outline turns at an on-curve point for the point to be a corner, not a smooth point (a smooth
#: point's handles are in line within a few degrees): the tidy step's (``TidySettings.corner_turn``) and the
#: rounded corners' (:mod:`glyph2vec.outlines.corners`).
CORNER_TURN = 30.0


@dataclass(frozen=True)
class TidySettings:
    """The tidy step's tolerances (:mod:`glyph2vec.outlines.tidy`), named once; lengths in font units of
    the written fonts (a cap height of 700)."""

    zone_tolerance: float = 24.0  # a flat edge or extremum this near a zone is put on it (3.4% of the cap height;
    #   16 left a generated I and T 23-26 units under the cap height once the references' codes were refined)
    overshoot_most: float = 30.0  # a round letter passing a zone by up to this overshoots it
    bounce: float = 0.5  # flat letters spread (median deviation) over this x the tolerance: a bouncing design
    straight_angle: float = 5.0  # degrees: lines and handles this near horizontal or vertical become so
    corner_turn: float = CORNER_TURN  # degrees: a point the outline turns this much at is a corner
    flat_cut_angle: float = 12.0  # degrees: a line this near flat from a point put on a zone goes onto it too
    flat_line: float = 20.0  # a level line this long is a flat edge (a shorter one may be a bowl's bottom)
    shortest_line: float = 2.0  # shorter lines are left as they are (a step of a pixel face)
    align_within: float = 4.0  # lines of one glyph this near share one line (an H's stem either side of its bar)
    group_spread: float = 24.0  # points that would share a line but spread more than this are left
    upright_angle: float = 5.0  # degrees: stems leaning less make an upright face (as straight_angle: made upright)
    lean_most: float = 25.0  # degrees: lines leaning more are not stems (diagonals)
    stem_line: float = 60.0  # lines shorter than this are not stems (nor count towards the lean)
    stem_most: float = 250.0  # a stem is no wider than this (a heavy face's capital stem is about 200)
    stem_tolerance: float = 0.16  # stems within this share of their cluster's width are made one width
    straight_curve: float = 2.0  # a curve whose handles lie this near its chord is a line
    level_tolerance: float = 0.2  # a model's glyph whose stem is within this share of its font's is made
    #   that width by its field's level, before fitting (:mod:`glyph2vec.outlines.stems`; 0: not)
    join_depth: float = 29.0  # a model's glyph in more pieces than its letter has is joined along its field's
    #   lowest way where that way stays this near zero (1.5 canvas pixels; :mod:`glyph2vec.outlines.mend`; 0: not)
    open_depth: float = 29.0  # a counter its letter has and the glyph lacks is opened at its field's highest
    #   hill inside the ink where the hill comes this near zero (0: not)
    join_width: float = 19.0  # a joining stroke is at least this wide (a canvas pixel; more than the spurs CURVES
    #   opens, 16)
    open_width: float = 12.0  # an opened counter reaches this far below its hill's top


#: The tidy step by source, named once. ``TIDY_CURVES``: a model's own curves (style-transfer, export,
#: reconstruct, interpolate, vectorize --no-follow), whose zones, lines and stems are the model's guess:
#: the defaults above. ``TIDY_FOLLOWED``: an outline that follows an image (vectorize), whose drawing is
#: the design: only what is off by a few units is put right (zones within 3 units, points that would
#: share a line within 3 units of one another, stems within 3% of their mode; no merging of nearby
#: lines, no field levels: a drawing's field is no model's). Measured (BENCHMARKS.md, "Typeface
#: structure" and "Large drawings"): on a val font's 26 capitals drawn at 400 px the defaults cost 0.016
#: of shape IoU against the true outline, these 0.003; on the structure bench's 8 fonts drawn at cap
#: 300 px stems within 3% took the stem CV from 0.033 to 0.029 for 0.0011 of shape IoU.
TIDY_CURVES = TidySettings()
TIDY_FOLLOWED = TidySettings(zone_tolerance=3.0, align_within=0.0, stem_tolerance=0.03, group_spread=3.0,
                             flat_cut_angle=0.0, straight_curve=0.0, level_tolerance=0.0, join_depth=0.0,
                             open_depth=0.0)
#: The pitch (field units) of the followed fields TIDY_FOLLOWED was chosen on: drawings at a cap height of
#: 300-400 px, followed 8x finer than the canvas.
TIDY_FOLLOWED_PITCH = 2.0 / 512
#: ``TIDY_COARSE``: a 64x64 image followed 4x finer (FOLLOWED_PITCH), whose edges are known only to its own
#: pixel (19 font units): zones within 4.5 units, points that would share a line within 6. Measured on the
#: 8 fonts of the Typeface structure bench's 64x64 folders (BENCHMARKS.md): semi 0.63 -> 0.08 a glyph,
#: zone 0.20 -> 0.12, shape IoU against the true glyphs 0.9684 -> 0.9668; zones within 6 cost 0.0025.
TIDY_COARSE = replace(TIDY_FOLLOWED, zone_tolerance=4.5, group_spread=6.0)


def followed_tidy(pitch: float) -> TidySettings:
    """The tidy step for a followed field of ``pitch`` field units: TIDY_FOLLOWED up to
    :data:`TIDY_FOLLOWED_PITCH`, TIDY_COARSE from FOLLOWED_PITCH, their tolerances linear between."""
    k = min(max((pitch - TIDY_FOLLOWED_PITCH) / (FOLLOWED_PITCH - TIDY_FOLLOWED_PITCH), 0.0), 1.0)
    if k == 0.0:
        return TIDY_FOLLOWED
    return replace(TIDY_FOLLOWED, **{f: (1 - k) * getattr(TIDY_FOLLOWED, f) + k * getattr(TIDY_COARSE, f)
                                     for f in ("zone_tolerance", "group_spread")})


@dataclass(frozen=True)
class OutlineSettings:
    """How a field becomes an outline. Fields left None take the source's defaults (:data:`CURVES`
    for curve parameters, :data:`FOLLOWED` for a sampled field): :meth:`resolved`."""

    resolution: int = 512  # contour grid cells per side of the field square (laid over the ink only)
    tolerance: float | None = None  # max curve deviation from the contour, font units
    speck_area: float = DEFAULT_SPECK_AREA  # smaller contours are dropped, square font units
    hole_area: float | None = None  # smaller holes are filled, square font units (None: speck_area)
    corner_angle: float | None = None  # degrees of turning that make a corner
    corner_span: float = 10.0  # arc length on each side over which the turning is measured, font units
    clean_radius: float | None = None  # closing radius, font units: notches narrower than twice it go
    spur_radius: float | None = None  # opening radius, font units: spurs thinner than twice it go
    smooth: float | None = None  # Gaussian smoothing of the traced outline between corners, font units
    tidy: TidySettings | bool | None = True  # the tidy step over the font (True: TIDY_CURVES or TIDY_FOLLOWED
    #   by source; None or False: --no-tidy)

    @classmethod
    def chosen(cls, tolerance: float | None = None, tidy: bool = True) -> "OutlineSettings":
        """The settings a user's options choose: ``--tolerance`` (None: the source's default) and, with
        ``tidy`` False, ``--no-tidy``."""
        settings = cls(tolerance=tolerance)
        return settings if tidy else replace(settings, tidy=None)

    @property
    def pitch(self) -> float:
        """The contour grid's pitch, field units (the field square is 2 across)."""
        return 2.0 / self.resolution

    def resolved(self, from_curves: bool, pitch: float | None = None) -> "ResolvedOutlineSettings":
        """These settings with every None taken from the source's defaults; a sampled field finer
        than vectorize's 64x64 follow (``pitch``, field units) scales FOLLOWED's lengths down with
        its pitch: a drawing followed at its own resolution keeps detail at that scale."""
        defaults = CURVES if from_curves else FOLLOWED
        if not from_curves and pitch is not None and pitch < FOLLOWED_PITCH:
            defaults = {k: v if k == "corner_angle" else v * pitch / FOLLOWED_PITCH for k, v in defaults.items()}
        given = {f.name: getattr(self, f.name) for f in fields(self)}
        return ResolvedOutlineSettings(**{**given, **{k: v for k, v in defaults.items() if given[k] is None}})


@dataclass(frozen=True)
class ResolvedOutlineSettings:
    """:class:`OutlineSettings` with every length and angle given for one source
    (:meth:`OutlineSettings.resolved`): what the fit of a glyph reads. Its own type, so that a setting
    left unset fails where the settings are made, not deep in a fit. The tidy step is still given as
    :class:`OutlineSettings` gives it (``True``: by source, resolved over a whole font by the pipeline)."""

    resolution: int  # contour grid cells per side of the field square
    tolerance: float  # max curve deviation from the contour, font units
    speck_area: float  # smaller contours are dropped, square font units
    hole_area: float | None  # smaller holes are filled, square font units (None: only specks are)
    corner_angle: float  # degrees of turning that make a corner
    corner_span: float  # arc length on each side over which the turning is measured, font units
    clean_radius: float  # closing radius, font units
    spur_radius: float  # opening radius, font units
    smooth: float  # Gaussian smoothing of the traced outline between corners, font units
    tidy: TidySettings | bool | None  # the tidy step over the font, as OutlineSettings.tidy

    def __post_init__(self):
        unset = [f.name for f in fields(self) if f.name not in ("hole_area", "tidy") and getattr(self, f.name) is None]
        if unset:
            raise ConfigError(f"outline settings left unset: {', '.join(unset)}")

    @property
    def pitch(self) -> float:
        """The contour grid's pitch, field units (the field square is 2 across)."""
        return 2.0 / self.resolution

    def resolved(self, from_curves: bool, pitch: float | None = None) -> "ResolvedOutlineSettings":
        """Already resolved: these settings, whatever the source."""
        return self


#: Glyphs drawn as their contour (an outline face): the fit's tolerance, its closing, opening and smoothing,
#: and the tidy step's zone and line tolerances are at most these shares of the line's width, so that no
#: step can move one side of a line onto the other.
LINE_SHARE_FIT = 0.2
LINE_SHARE_TIDY = 0.4


def for_lines(settings: OutlineSettings, line: float) -> ResolvedOutlineSettings:
    """``settings`` (resolved as a model's curves) for glyphs drawn as their contour in a line ``line``
    font units wide (:func:`glyph2vec.shapes.raster.contour_ramp`)."""
    s = settings.resolved(from_curves=True)
    fit = LINE_SHARE_FIT * line
    tidy = TIDY_CURVES if s.tidy is True else s.tidy
    if tidy:
        near = LINE_SHARE_TIDY * line
        tidy = replace(tidy, zone_tolerance=min(tidy.zone_tolerance, near), group_spread=min(tidy.group_spread, near),
                       align_within=min(tidy.align_within, near / 2), level_tolerance=0.0)
    return replace(s, tolerance=min(s.tolerance, 2 * fit), clean_radius=min(s.clean_radius, fit),
                   spur_radius=min(s.spur_radius, fit), smooth=min(s.smooth, fit), tidy=tidy)
