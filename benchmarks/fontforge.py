"""FontForge's validate on written fonts (a development-only judge of outlines)."""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path


#: FontForge's validation bits that a type designer would fix by hand.
FF_OPEN, FF_SELF_INTERSECT, FF_DIRECTION, FF_EXTREMA = 0x2, 0x4, 0x8, 0x20


FONTFORGE_PYTHON = "/usr/bin/python3"  # Debian's python3-fontforge


FF_SNIPPET = """
import fontforge, json, sys
out = {}
for path in sys.argv[1:]:
    f = fontforge.open(path)
    rows = []
    for g in f.glyphs():
        if g.glyphname in (".notdef", "space") or not g.foreground:
            continue
        rows.append(g.validate(True))
    out[path] = rows
    f.close()
print(json.dumps(out))
"""


def fontforge_report(paths: list[Path]) -> dict | None:
    """Share of glyphs FontForge's validate finds clean (no open contour, self-intersection, wrong
    direction or missing extremum), and each problem per glyph; None without FontForge."""
    if not Path(FONTFORGE_PYTHON).exists():
        return None
    r = subprocess.run([FONTFORGE_PYTHON, "-c", FF_SNIPPET, *map(str, paths)], capture_output=True, text=True)
    if r.returncode != 0:
        return None
    masks = [m for rows in json.loads(r.stdout.strip().splitlines()[-1]).values() for m in rows]
    bad = FF_OPEN | FF_SELF_INTERSECT | FF_DIRECTION | FF_EXTREMA
    n = max(len(masks), 1)
    return {"glyphs": len(masks), "clean": sum(1 for m in masks if not m & bad) / n,
            "clean_but_direction": sum(1 for m in masks if not m & (bad & ~FF_DIRECTION)) / n,
            "self_intersections": sum(1 for m in masks if m & FF_SELF_INTERSECT) / n,
            "missing_extrema": sum(1 for m in masks if m & FF_EXTREMA) / n,
            "wrong_direction": sum(1 for m in masks if m & FF_DIRECTION) / n}


def fontforge_of(outlines: list) -> dict | None:
    """FontForge's verdict on outlines, 26 to a font (one font maps a character once), whatever their letter."""
    from glyph2vec.fonts.build import write_font

    with tempfile.TemporaryDirectory() as d:
        fonts = []
        for k in range(0, len(outlines), 26):
            path = Path(d) / f"sample{k}.ttf"
            write_font({chr(ord("A") + i): o for i, o in enumerate(outlines[k:k + 26])}, path, kern=False)
            fonts.append(path)
        return fontforge_report(fonts)


def share(ff: dict | None) -> str:
    return f"{ff['clean']:.0%}" if ff else "no FontForge"
