"""vectorize --each before and after a change, on one machine in one sitting: the Batches bench's 40 val fonts
(62 glyphs at a cap height of 100 px) and its 12 fonts of 26 capitals, each batch a whole process, an older
version run from a git worktree of it, alternated twice, beside ``python -c "import torch"``.

    git worktree add /tmp/old REV && python tools/batch_ab.py /tmp/old
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(old: Path, corpus: Path = ROOT.parent / "shared" / "fonts") -> None:
    sys.path.insert(0, str(ROOT))
    from benchmarks.batch import SMALL_FONTS, UPPER, _draw_inputs, _fonts
    from glyph2vec.files import file_stem

    tmp = Path(tempfile.mkdtemp())
    fonts = _fonts(corpus, 40)
    _draw_inputs(fonts, tmp / "folders", tmp / "refs")
    for f in fonts[:SMALL_FONTS]:
        (tmp / "caps" / f.stem).mkdir(parents=True)
        for c in UPPER:
            name = f"{file_stem(c)}.png"
            (tmp / "caps" / f.stem / name).write_bytes((tmp / "folders" / f.stem / name).read_bytes())

    def run(env, args) -> float:
        t = time.perf_counter()
        subprocess.run([sys.executable, *args], env=env, check=True, capture_output=True)
        return time.perf_counter() - t

    base = {**os.environ, "SOURCE_DATE_EPOCH": "1700000000"}
    versions = (("before", {**base, "PYTHONPATH": str(old)}), ("after", base))
    for k, (label, env) in enumerate(versions * 2):
        torch_s = min(run(env, ["-c", "import torch"]) for _ in range(3))
        big = run(env, ["-m", "glyph2vec", "-q", "vectorize", "--each", str(tmp / "folders"), "-o", str(tmp / f"o{k}")])
        small = run(env, ["-m", "glyph2vec", "-q", "vectorize", "--each", str(tmp / "caps"), "-o", str(tmp / f"c{k}")])
        print(f"{label}: import torch {torch_s:.2f} s; 40 fonts of 62 glyphs {big:.1f} s ({60 * 40 / big:.1f} fonts "
              f"a minute); 12 fonts of 26 capitals {small:.1f} s ({60 * SMALL_FONTS / small:.1f} fonts a minute)",
              flush=True)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
