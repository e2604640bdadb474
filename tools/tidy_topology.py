"""Pieces and counters of fonts against a reference set, glyph by glyph over A–Z a–z 0–9 (overlaps
removed by skia-pathops, a piece an outer contour, a counter an inner one): how many glyphs of each
other folder differ from the first folder's fonts of the same name.

    python tools/tidy_topology.py TRUE_DIR TIDIED_DIR UNTIDIED_DIR
(the folders hold fonts of the same file names, e.g. from ``style-transfer --each`` with and without
``--no-tidy``, and links to the true fonts)
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def topology(font, ch: str):
    """(pieces, counters) of a glyph, overlaps removed (:func:`glyph2vec.outlines.topology.recording_topology`)."""
    from benchmarks.structure import _glyph_recording
    from glyph2vec.outlines.topology import recording_topology

    t = recording_topology(_glyph_recording(font, ch))
    return t.pieces, t.counters


if __name__ == "__main__":
    from fontTools.ttLib import TTFont

    from benchmarks.structure import ALNUM

    dirs = [Path(d) for d in sys.argv[1:]]
    names = sorted(p.name for p in dirs[0].glob("*.[ot]tf"))
    for d in dirs[1:]:
        pieces = counters = 0
        for n in names:
            a, b = TTFont(str(dirs[0] / n)), TTFont(str(d / n))
            for ch in ALNUM:
                (pa, ca), (pb, cb) = topology(a, ch), topology(b, ch)
                pieces += pa != pb
                counters += ca != cb
        print(f"{d}: pieces differ in {pieces}, counters in {counters} of {len(names) * len(ALNUM)} glyphs")
