"""Glyph files: the one naming rule (read by vectorize and style-transfer, written by every writer)
and atomic writes.

Reading, a file stem names a character as ``A``, ``a``, ``U+0041``, ``uni0041`` or, in the UFO
convention for case-insensitive disks, ``A_`` (a capital followed by an underscore).
Writing, the stem is ``A_`` for a capital, the character itself for a lowercase letter or digit,
and ``U+XXXX`` for anything else: no two characters share a name, even on a disk that ignores case.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

_CODE_POINT = re.compile(r"^(?:U\+|u\+|uni|u)([0-9A-Fa-f]{4,6})$")
_UFO_CAPITAL = re.compile(r"^([A-Z])_$")


def char_from_stem(stem: str) -> str | None:
    """'A' / 'A_' / 'U+0041' / 'uni0041' -> 'A'; 'a' -> 'a'; anything else -> None."""
    if len(stem) == 1 and stem.isprintable() and not stem.isspace():
        return stem
    m = _UFO_CAPITAL.match(stem)
    if m:
        return m.group(1)
    m = _CODE_POINT.match(stem)
    if m:
        cp = int(m.group(1), 16)
        if cp <= 0x10FFFF:
            ch = chr(cp)
            return ch if ch.isprintable() and not ch.isspace() else None
    return None


def char_from_filename(path) -> str | None:
    return char_from_stem(Path(path).stem)


def file_stem(ch: str) -> str:
    """A file stem for a character that cannot clash with another's on a case-insensitive disk."""
    if ch.isascii() and ch.isupper():
        return f"{ch}_"
    if ch.isascii() and (ch.islower() or ch.isdigit()):
        return ch
    return f"U+{ord(ch):04X}"


def write_atomic(path, data: bytes | str) -> None:
    """Write a file so that it is either the old one or the complete new one: a temporary file in
    the same folder, flushed to disk, then renamed over ``path``."""
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); give it what a plain open() would (0666 less the umask)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
