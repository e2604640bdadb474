"""The substitution features of a font with alternates and ligatures (glyph keys, :mod:`glyph2vec.charsets`),
as OpenType feature code that the TTF/OTF builder compiles and a UFO carries in ``features.fea``.

- ``liga``: each ligature glyph (``f_i``) replaces its letters, whichever of their samples they are;
  the longest first (``f_f_i`` before ``f_f``).
- ``calt``: a letter drawn several times cycles its samples through running text, so that a letter never
  follows a sample of itself: an occurrence takes the sample after the one of the nearest earlier
  occurrence of that letter within :data:`CALT_WINDOW` glyphs (the first one, or one further away, its
  default). "banana" sets a, n, a.alt1, n.alt1, a, n; "little" l, i, t, t.alt1, l.alt1, e.

Rules read glyphs already substituted (OpenType applies a contextual lookup left to right), so one
lookup carries the cycle; the liga lookup comes first, so a ligature is made before its letters cycle.
"""

from __future__ import annotations

from ..charsets import glyph_key, key_sample, key_text
from .metadata import glyph_name

#: How far back (glyphs) an earlier occurrence of a letter decides its sample.
CALT_WINDOW = 5


def samples_of(keys) -> dict[str, int]:
    """{text: how many samples it has (1 + its alternates)} for the texts that have alternates."""
    counts: dict[str, int] = {}
    for k in keys:
        counts[key_text(k)] = max(counts.get(key_text(k), 1), key_sample(k) + 1)
    return {t: n for t, n in counts.items() if n > 1 and all(glyph_key(t, s) in keys for s in range(n))}


def _any_sample(text: str, counts: dict[str, int]) -> str:
    names = [glyph_name(glyph_key(text, s)) for s in range(counts.get(text, 1))]
    return names[0] if len(names) == 1 else "[" + " ".join(names) + "]"


def liga_rules(keys) -> str:
    """The ``liga`` feature (empty when there is no ligature)."""
    keys = set(keys)
    counts = samples_of(keys)
    ligs = sorted((k for k in keys if len(key_text(k)) > 1 and key_sample(k) == 0), key=lambda k: (-len(k), k))
    rules = [f"    sub {' '.join(_any_sample(c, counts) for c in lig)} by {glyph_name(lig)};" for lig in ligs
             if all(c in keys for c in lig)]
    if not rules:
        return ""
    return "lookup ligatures {\n" + "\n".join(rules) + "\n} ligatures;\n\nfeature liga {\n    lookup ligatures;\n} liga;\n"


def calt_rules(keys, window: int = CALT_WINDOW) -> str:
    """The ``calt`` feature cycling every letter's samples (empty when no letter has alternates)."""
    keys = set(keys)
    counts = samples_of(keys)
    if not counts:
        return ""
    every = sorted({glyph_name(k) for k in keys})
    lines = ["@calt_any = [" + " ".join(every) + "];", "lookup cycle_samples {"]
    for d in range(1, window + 1):  # the nearest earlier occurrence first: the first rule that matches applies
        gap = " @calt_any" * (d - 1)
        for text, n in sorted(counts.items()):
            default = glyph_name(text)
            for s in range(n):
                earlier, after = glyph_name(glyph_key(text, s)), (s + 1) % n
                if after == 0:  # after the last sample comes the default again: nothing to substitute
                    lines.append(f"    ignore sub {earlier}{gap} {default}';")
                else:
                    lines.append(f"    sub {earlier}{gap} {default}' by {glyph_name(glyph_key(text, after))};")
    lines += ["} cycle_samples;", "", "feature calt {", "    lookup cycle_samples;", "} calt;", ""]
    return "\n".join(lines)


def substitution_features(keys) -> str:
    """``liga`` then ``calt`` for a font's glyph keys ('' when it has neither ligatures nor alternates)."""
    return liga_rules(keys) + calt_rules(keys)
