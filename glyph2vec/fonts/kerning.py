"""Pair kerning from outlines: the profile method spacing tools use.

Every glyph is cut by horizontal scan lines; its *left* and *right profiles* are the
leftmost and rightmost ink on each line. For a pair (L, R) set with L's advance, the gap on a
line is ``advance_L - right_L(y) + left_R(y)``, over the lines where both glyphs have ink. The
pair's *optical gap* is the mean of that gap with white deeper than ``depth`` beyond the
closest approach counted as ``depth`` (a deep bay reads as open space only up to a point).
Side bearings make most pairs' optical gaps alike; a pair whose optical gap is far from the
usual one of its case group (capital-capital, capital-lowercase, ...; the median over the
group's pairs) is kerned by ``strength`` times the difference, never so far that the glyphs
come closer than ``clearance`` anywhere.

Pure functions of outlines in font units (y up); every length in :class:`KernSettings` is in
font units at the written cap height (700 of 1000). The result is a dict of pairs to integer
adjustments that :func:`glyph2vec.fonts.build.build_font` writes as a GPOS ``kern`` feature.

The defaults were chosen on 120 kerned training fonts' own outlines and advances
(``python tools/kern_tune.py data/train62.npz``, 720 settings): mean absolute error against
their own adjustments, written units, capital pairs 20.9 (no kerning: 66.7), mixed-case 22.5
(49.8), lowercase 8.4 (10.2), and 3.6 on control pairs that fonts rarely kern (1.4). Loosening
pairs (positive adjustments) made every group worse.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..outlines.bezier import flatten_recording

#: The capital pairs that carry most kerning in practice.
CAPITAL_PAIRS = ("AV", "AW", "AY", "AT", "LT", "LV", "LY", "TA", "VA", "WA", "YA", "FA", "PA")
#: Their lowercase and mixed-case partners.
LOWERCASE_PAIRS = ("av", "aw", "ay", "va", "wa", "ya", "ty", "yo", "ov", "vo")
MIXED_PAIRS = ("Ta", "Te", "To", "Tr", "Ty", "Va", "Ve", "Vo", "Wa", "We", "Wo", "Ya", "Ye", "Yo",
               "Fa", "Fo", "Pa", "Pe", "Po", "Av", "Aw", "Ay", "Lv", "Ly")
#: Pairs that fonts rarely kern: the method must leave them (nearly) alone.
CONTROL_PAIRS = ("HH", "HO", "OH", "OO", "HI", "NN", "DO", "nn", "no", "on", "oo", "nu", "Hn", "Ho",
                 "On", "00", "11", "12", "34", "56", "78", "90")
#: Scan lines run over this height range, font units at the written cap height (descenders to accents).
SCAN_BOTTOM, SCAN_TOP = -300.0, 1000.0
#: Groups least used for a reference gap before falling back to every pair.
MIN_GROUP_PAIRS = 16


@dataclass(frozen=True)
class KernSettings:
    pitch: float = 10.0  # font units between scan lines
    depth: float = 70.0  # white deeper than this beyond the closest approach counts as this, font units
    strength: float = 0.5  # share of the optical-gap difference that is kerned
    min_kern: float = 20.0  # smaller adjustments are dropped, font units
    max_kern: float = 250.0  # no adjustment beyond this in either direction, font units
    clearance: float = 10.0  # the kerned pair's closest approach stays at least this, font units
    loosen: bool = False  # also kern pairs apart (positive adjustments)


@dataclass(frozen=True)
class Profile:
    """A glyph's profiles on the scan lines ``ys``: leftmost and rightmost ink (NaN: none)."""

    ys: np.ndarray
    left: np.ndarray
    right: np.ndarray
    advance: float


def scan_lines(bottom: float, top: float, pitch: float) -> np.ndarray:
    """Scan-line heights from ``bottom`` to ``top`` every ``pitch`` (half a pitch in from each end)."""
    n = max(1, int(np.ceil((top - bottom) / pitch)))
    return bottom + (np.arange(n) + 0.5) * (top - bottom) / n


def profile(recording, advance: float, ys: np.ndarray, flatness: float = 2.0) -> Profile:
    """Left and right profiles of an outline (a pen recording in font units) on the lines ``ys``."""
    left = np.full(len(ys), np.nan)
    right = np.full(len(ys), np.nan)
    for poly in flatten_recording(recording, flatness):
        a, b = poly, np.roll(poly, -1, axis=0)
        y0, y1 = a[:, 1][None, :], b[:, 1][None, :]
        y = ys[:, None]
        cross = (np.minimum(y0, y1) <= y) & (y < np.maximum(y0, y1))
        with np.errstate(divide="ignore", invalid="ignore"):  # level edges never cross
            t = (y - y0) / (y1 - y0)
            x = a[:, 0][None, :] + t * (b[:, 0] - a[:, 0])[None, :]
        lo = np.where(cross, x, np.inf).min(axis=1)
        hi = np.where(cross, x, -np.inf).max(axis=1)
        hit = np.isfinite(lo)
        left = np.where(hit, np.fmin(left, lo), left)
        right = np.where(hit, np.fmax(right, hi), right)
    return Profile(ys, left, right, float(advance))


def _group(ch: str) -> str:
    return "u" if ch.isupper() else "l" if ch.islower() else "d" if ch.isdigit() else "o"


def pair_gaps(profiles: dict[str, Profile], settings: KernSettings = KernSettings()):
    """(pairs, closest approach, optical gap) for every ordered pair of characters with ink on
    common lines; the arrays are aligned with ``pairs``."""
    chars = [c for c, p in profiles.items() if np.isfinite(p.left).any()]
    if not chars:
        return [], np.zeros(0), np.zeros(0)
    right = np.stack([profiles[c].advance - profiles[c].right for c in chars])  # (N, Y) white right of ink
    left = np.stack([profiles[c].left for c in chars])  # (N, Y) white left of ink
    gap = right[:, None, :] + left[None, :, :]  # (N, N, Y): L's right white + R's left white
    valid = np.isfinite(gap)
    closest = np.where(valid, gap, np.inf).min(axis=2)  # (N, N)
    capped = np.minimum(gap, closest[..., None] + settings.depth)
    count = valid.sum(axis=2)
    optical = np.where(valid, capped, 0.0).sum(axis=2) / np.maximum(count, 1)
    keep = count > 0
    ii, jj = np.nonzero(keep)
    pairs = [(chars[i], chars[j]) for i, j in zip(ii, jj)]
    return pairs, closest[ii, jj], optical[ii, jj]


def kern_pairs(profiles: dict[str, Profile], settings: KernSettings = KernSettings()) -> dict[tuple[str, str], int]:
    """Pair adjustments (font units; negative tightens) for the characters of ``profiles``."""
    pairs, closest, optical = pair_gaps(profiles, settings)
    if not pairs:
        return {}
    groups = np.array([_group(a) + _group(b) for a, b in pairs])
    reference = np.full(len(pairs), float(np.median(optical)))
    for g in set(groups.tolist()):
        mask = groups == g
        if mask.sum() >= MIN_GROUP_PAIRS:
            reference[mask] = float(np.median(optical[mask]))
    kern = settings.strength * (reference - optical)
    kern = np.maximum(kern, settings.clearance - closest)  # never closer than the clearance
    if not settings.loosen:
        kern = np.minimum(kern, 0.0)
    kern = np.clip(kern, -settings.max_kern, settings.max_kern)
    out = {}
    for pair, k in zip(pairs, kern):
        if abs(k) >= settings.min_kern:
            out[pair] = int(round(k))
    return out


def outline_profiles(outlines: dict, settings: KernSettings = KernSettings(), bottom: float = SCAN_BOTTOM,
                     top: float = SCAN_TOP) -> dict[str, Profile]:
    """Profiles of written glyphs (``{char: GlyphOutline}``) on common scan lines."""
    ys = scan_lines(bottom, top, settings.pitch)
    return {c: profile(o.recording, o.advance, ys) for c, o in outlines.items() if o.bounds}
