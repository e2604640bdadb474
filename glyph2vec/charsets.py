"""Character sets by name: what ``--chars`` takes everywhere (``dataset build``, ``style-transfer``,
a sheet's letters). Plain Python, so the command line checks the option before importing anything."""

from __future__ import annotations

from .errors import InputError

UPPER = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
LOWER = "abcdefghijklmnopqrstuvwxyz"
DIGITS = "0123456789"
#: Named character sets for ``--chars`` (names may be joined with ``+``: ``upper+digits``).
CHAR_SETS = {"upper": UPPER, "lower": LOWER, "digits": DIGITS, "alnum": UPPER + LOWER + DIGITS}


def parse_chars(spec: str) -> str:
    """``--chars``: a set name (``alnum``, ``upper``, ``lower``, ``digits``), names joined by ``+``,
    or the characters themselves. Raises :class:`InputError` for an empty, repeated or
    non-printable entry."""
    names = spec.split("+")
    if spec and all(n in CHAR_SETS for n in names):
        chars = "".join(CHAR_SETS[n] for n in names)
    else:
        chars = spec
    if not chars:
        raise InputError("the character set is empty")
    bad = [c for c in chars if not c.isprintable() or c.isspace()]
    if bad:
        raise InputError(f"--chars {spec!r}: {bad[0]!r} is not a printable character "
                           f"(set names: {', '.join(CHAR_SETS)})")
    repeated = sorted({c for c in chars if chars.count(c) > 1})
    if repeated:
        raise InputError(f"--chars {spec!r}: {''.join(repeated)!r} given more than once")
    return chars
