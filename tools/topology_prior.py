"""Add each character's topology in the training fonts to glyph2vec/char_metrics.json (key
``topology``): for A–Z a–z 0–9, how many training fonts draw it in n pieces and with m counters
(:func:`glyph2vec.outlines.topology.recording_topology`: overlaps removed; specks and pinholes left out). What a generated glyph is
made whole towards (:mod:`glyph2vec.outlines.mend`).

    python tools/topology_prior.py ../shared/fonts/train
"""

import json
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from glyph2vec.charsets import CHAR_SETS  # noqa: E402
from glyph2vec.outlines.topology import recording_topology

ALNUM = CHAR_SETS["alnum"]
#: Specks and pinholes not counted (square units at 1000 units an em): the written outlines' least areas
#: (glyph2vec.outlines.policy: speck_area 100, CURVES hole_area 1000).
LEAST_PIECE, LEAST_HOLE = 100.0, 1000.0


def font_topologies(path: Path) -> dict:
    from fontTools.pens.recordingPen import DecomposingRecordingPen
    from fontTools.ttLib import TTFont

    try:
        font = TTFont(str(path), fontNumber=0, lazy=True)
        gs, cmap = font.getGlyphSet(), font.getBestCmap()
    except Exception:  # noqa: BLE001 - a font fontTools cannot read is left out of the count
        return {}
    k = (font["head"].unitsPerEm / 1000) ** 2  # the outline's least areas at a cap height of about 700
    out = {}
    for ch in ALNUM:
        name = cmap.get(ord(ch))
        if name is None:
            continue
        rec = DecomposingRecordingPen(gs)
        try:
            gs[name].draw(rec)
            t = recording_topology(rec.value, LEAST_PIECE * k, LEAST_HOLE * k)
        except Exception:  # noqa: BLE001
            continue
        if t.pieces:
            out[ch] = (t.pieces, t.counters)
    return out


if __name__ == "__main__":
    from concurrent.futures import ProcessPoolExecutor

    fonts = sorted(p for p in Path(sys.argv[1]).iterdir() if p.suffix.lower() in (".ttf", ".otf", ".ttc"))
    pieces = {ch: Counter() for ch in ALNUM}
    counters = {ch: Counter() for ch in ALNUM}
    with ProcessPoolExecutor(2) as pool:
        for got in pool.map(font_topologies, fonts, chunksize=16):
            for ch, (p, c) in got.items():
                pieces[ch][p] += 1
                counters[ch][c] += 1
    target = Path(__file__).resolve().parents[1] / "glyph2vec" / "char_metrics.json"
    doc = json.loads(target.read_text(encoding="utf-8"))
    doc["topology_source"] = (f"{Path(sys.argv[1]).name}: {len(fonts)} training fonts' outlines, overlaps removed "
                              "(tools/topology_prior.py; specks under 100 and holes under 1000 square units at 1000 an em not counted): fonts by pieces and by counters")
    doc["topology"] = {ch: {"pieces": {str(k): v for k, v in sorted(pieces[ch].items())},
                            "counters": {str(k): v for k, v in sorted(counters[ch].items())}} for ch in ALNUM}
    target.write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    for ch in ALNUM:
        print(ch, dict(pieces[ch].most_common(3)), dict(counters[ch].most_common(3)))
