"""The dataset builder's speed on the training corpus."""

from __future__ import annotations

import os
import time
from pathlib import Path


def bench_dataset(lines: list[str], corpus: Path) -> None:
    from glyph2vec.learning.dataset import build_dataset, collect_font_paths

    train = corpus / "train"
    lines += ["## Dataset build", ""]
    if not train.is_dir():
        lines += [f"Skipped: {train} not found.", ""]
        return
    paths = collect_font_paths([train])
    for chars, label in (("upper", "A–Z"), ("alnum", "A–Z a–z 0–9, the set the models are trained on")):
        t = time.perf_counter()
        ds, rep = build_dataset(paths, chars, size=64, jobs=os.cpu_count())
        dt = time.perf_counter() - t
        lines += [f"Command: `glyph2vec dataset build {train} --chars {chars} -o train.npz` ({label}, 64×64, "
                  "all cores).", "",
                  f"- {rep.summary()}", f"- wall time: {dt:.1f} s on {os.cpu_count()} cores "
                  f"({ds.images.nbytes / 1e6:.0f} MB of uint8 glyphs)", ""]
        del ds
