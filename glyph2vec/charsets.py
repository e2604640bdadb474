"""Character sets by name: what ``--chars`` takes everywhere (``dataset build``, ``style-transfer``,
a sheet's letters). Plain Python, so the command line checks the option before importing anything."""

from __future__ import annotations

from .errors import InputError

UPPER = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
LOWER = "abcdefghijklmnopqrstuvwxyz"
DIGITS = "0123456789"
#: The punctuation and symbols of printable ASCII (what is neither a letter, a digit nor the space).
PRINTABLE_MARKS = "".join(chr(c) for c in range(0x21, 0x7F) if not chr(c).isalnum())
#: Named character sets for ``--chars`` (names may be joined with ``+``: ``upper+digits``).
#: The printable ASCII punctuation and symbols, in code point order (Python's ``string.punctuation``).
PUNCT = "!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~"
CHAR_SETS = {"upper": UPPER, "lower": LOWER, "digits": DIGITS, "alnum": UPPER + LOWER + DIGITS, "punct": PUNCT,
             "ascii": UPPER + LOWER + DIGITS + PUNCT}


def unknown_set_name(spec: str) -> None:
    """Raise :class:`InputError` when a ``--chars`` that names a letter twice reads as a misspelt set name
    (a word of three or more lowercase letters, such as ``nosuchset``) rather than as characters."""
    for token in spec.split():
        words = token.split("+")
        if any(w not in CHAR_SETS and len(w) > 2 and w.isascii() and w.isalpha() and w.islower()
               and len(set(w)) < len(w) for w in words):
            raise InputError(f"--chars {spec!r}: not a set name (the names: {', '.join(CHAR_SETS)}; join them "
                             "with +), and as characters it names a letter twice")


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
    if repeated and chars == spec:
        unknown_set_name(spec)
    if repeated:
        raise InputError(f"--chars {spec!r}: {''.join(repeated)!r} given more than once")
    return chars


# --------------------------------------------------------------------------- entries and glyph keys
#
# A font's glyphs are keyed by *glyph keys*: a character ("a") is its default glyph; a text of several
# characters ("fi") is their ligature; either followed by SAMPLE_MARK and a number ("a 1") is the
# alternate drawn as that sample (the first sample, 0, is the default and carries no number). A space
# is never part of a character set (:func:`parse_chars` refuses it), so no key can be read two ways.

#: Between a glyph key's text and its sample number.
SAMPLE_MARK = " "
#: Joins the letters of a ligature in ``--chars`` and ``--ligatures`` (``f_i``), as AGL glyph names do.
LIGATURE_JOIN = "_"


def glyph_key(text: str, sample: int = 0) -> str:
    """The key of ``text``'s glyph drawn as sample ``sample`` (0: the default glyph)."""
    return text if sample == 0 else f"{text}{SAMPLE_MARK}{sample}"


def key_text(key: str) -> str:
    """The characters a glyph key stands for: 'a 1' -> 'a', 'fi' -> 'fi'."""
    return key.split(SAMPLE_MARK)[0]


def key_sample(key: str) -> int:
    """A glyph key's sample: 'a' -> 0, 'a 2' -> 2."""
    _, _, n = key.partition(SAMPLE_MARK)
    return int(n) if n else 0


def is_glyph_key(key) -> bool:
    """Whether ``key`` is a glyph key: printable characters without spaces, an optional sample number."""
    if not isinstance(key, str):
        return False
    text, mark, n = key.partition(SAMPLE_MARK)
    return (bool(text) and all(c.isprintable() and not c.isspace() for c in text)
            and (not mark or (n.isdigit() and int(n) > 0 and str(int(n)) == n)))


def key_char(key: str) -> str | None:
    """The one character whose glyph (default or alternate) a key is, None for a ligature."""
    text = key_text(key)
    return text if len(text) == 1 else None


def sample_keys(texts: list[str]) -> list[str]:
    """Each entry's glyph key by its place among the entries of the same text: the first is the default,
    the next ones its alternates (['a', 'b', 'a'] -> ['a', 'b', 'a 1'])."""
    seen: dict[str, int] = {}
    keys = []
    for t in texts:
        keys.append(glyph_key(t, seen.get(t, 0)))
        seen[t] = seen.get(t, 0) + 1
    return keys


def _ligature_token(token: str) -> str | None:
    """'f_i' -> 'fi' (a token of single characters joined by underscores), else None."""
    parts = token.split(LIGATURE_JOIN)
    if len(parts) >= 2 and all(len(p) == 1 for p in parts):
        return "".join(parts)
    return None


def parse_entries(spec: str) -> list[str]:
    """The entries of a sheet's or a template's ``--chars``, in order, a letter named twice kept twice
    (its second sample becomes an alternate). Whitespace separates tokens; a token is a set name (or
    names joined by ``+``), a ligature written ``f_i``, or characters one by one, where ``{fi}`` is one
    ligature entry (``{_}``: an underscore). Raises :class:`InputError` for an empty or malformed one."""
    entries: list[str] = []
    for token in spec.split():
        names = token.split("+")
        if all(n in CHAR_SETS for n in names):
            entries += list("".join(CHAR_SETS[n] for n in names))
            continue
        lig = _ligature_token(token)
        if lig is not None:
            entries.append(lig)
            continue
        k = 0
        while k < len(token):
            if token[k] == "{":
                end = token.find("}", k + 2)
                if end < 0:
                    raise InputError(f"--chars {spec!r}: an unclosed '{{' (write a ligature as {{fi}} or f_i)")
                entries.append(token[k + 1:end])
                k = end + 1
            else:
                entries.append(token[k])
                k += 1
    if not entries:
        raise InputError("the character set is empty")
    bad = [c for e in entries for c in e if not c.isprintable()]
    if bad:
        raise InputError(f"--chars {spec!r}: {bad[0]!r} is not a printable character")
    return entries


def parse_ligatures(spec: str) -> list[str]:
    """``--ligatures "fi fl ff_i"``: each word (underscores between its letters allowed) one ligature of
    two or more characters, none twice."""
    ligs = []
    for word in spec.split():
        text = _ligature_token(word) or word
        if len(text) < 2:
            raise InputError(f"--ligatures {spec!r}: {word!r} is one character, not a ligature")
        if not all(c.isprintable() for c in text):
            raise InputError(f"--ligatures {spec!r}: {word!r} holds a character that is not printable")
        if text in ligs:
            raise InputError(f"--ligatures {spec!r}: {word!r} given more than once")
        ligs.append(text)
    return ligs
