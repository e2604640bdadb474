"""Font names and weights: what a family or style name may hold (no control character, not empty), and the names
each format derives from them: the PostScript name (printable ASCII without ``[](){}<>/%`` or spaces,
at most 63 characters, as the OpenType spec and CFF require) and the ASCII text of a CFF font's
strings. Plain Python, so the command line checks a name before importing anything."""

from __future__ import annotations

import unicodedata

from .errors import InputError

#: The longest PostScript name (OpenType 'name' ID 6, CFF FontName).
MAX_POSTSCRIPT = 63
#: The weights a family may have (OS/2 usWeightClass), lightest and heaviest.
LIGHTEST_WEIGHT, HEAVIEST_WEIGHT = 100, 900


def nearest_weight(weight: float) -> int:
    """A weight as the nearest hundred a font can be, within LIGHTEST_WEIGHT-HEAVIEST_WEIGHT."""
    return int(min(HEAVIEST_WEIGHT, max(LIGHTEST_WEIGHT, round(weight / 100) * 100)))


#: The PostScript names of nameless parts.
DEFAULT_PS_FAMILY, DEFAULT_PS_STYLE = "Glyph2vec", "Regular"


def check_font_name(name: str, what: str = "--family") -> str:
    """A family or style name as given, or :class:`InputError` in one line: empty, or holding a control
    character (a tab, a newline, NUL...) that no font format can hold."""
    if not name or not name.strip():
        raise InputError(f"{what}: the name is empty")
    bad = [c for c in name if unicodedata.category(c) in ("Cc", "Cs", "Zl", "Zp")]
    if bad:
        raise InputError(f"{what} {name[:40]!r}: holds the control character U+{ord(bad[0]):04X}, which no font "
                         "name can hold")
    return name


def _ascii(text: str) -> str:
    """Text folded to ASCII: accents taken off (``Ärger`` -> ``Arger``), anything else left out."""
    return unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")


def _postscript_parts(family: str, style: str) -> tuple[str, str]:
    """The family's and the style's PostScript parts, whole: printable ASCII, accents folded, spaces and
    anything a PostScript name may not hold left out (the family keeps ``-`` and ``_``)."""
    ps_family = "".join(c for c in _ascii(family) if c.isalnum() or c in "-_") or DEFAULT_PS_FAMILY
    ps_style = "".join(c for c in _ascii(style) if c.isalnum()) or DEFAULT_PS_STYLE
    return ps_family, ps_style


def postscript_name(family: str, style: str) -> str:
    """``Family-Style`` of printable ASCII (accents folded, spaces and forbidden characters left out),
    cut to :data:`MAX_POSTSCRIPT` characters (:func:`postscript_note` says when)."""
    ps_family, ps_style = _postscript_parts(family, style)
    ps_family = ps_family[:MAX_POSTSCRIPT - 1 - min(len(ps_style), MAX_POSTSCRIPT // 2)]
    return f"{ps_family}-{ps_style}"[:MAX_POSTSCRIPT]


def postscript_note(family: str, style: str) -> str | None:
    """A warning when the PostScript name had to be cut to :data:`MAX_POSTSCRIPT` characters, else None."""
    full = len("-".join(_postscript_parts(family, style)))
    if full <= MAX_POSTSCRIPT:
        return None
    return (f"the PostScript name of {family[:30]!r}... would be {full} characters; cut to {MAX_POSTSCRIPT} "
            f"({postscript_name(family, style)})")


def cff_text(text: str) -> str:
    """A CFF font's string (FullName): ASCII, as CFF strings are (accents folded, emoji left out)."""
    return _ascii(text).strip() or DEFAULT_PS_FAMILY
