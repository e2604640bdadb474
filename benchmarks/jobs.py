"""What ``--jobs`` a batch should run with: a 3-font ``style-transfer --each`` and ``vectorize --each`` timed
with ``--jobs 1``, ``--jobs 2`` and the default, on a quiet machine and beside two busy loops (a loaded
2-core machine), each a whole process, beside ``python -c "import torch"`` in the same run.

    make bench ONLY=jobs        (or: python -m benchmarks.jobs, which prints the table)
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).parent.parent
ABEEZEE = ROOT / "examples" / "abeezee"
SETTINGS = (["--jobs", "1"], ["--jobs", "2"], [])


def _seconds(args: list[str], cwd: Path) -> float:
    t = time.perf_counter()
    subprocess.run(args, cwd=cwd, check=True, capture_output=True)
    return time.perf_counter() - t


@contextmanager
def _busy(loops: int):
    """``loops`` processes spinning on a CPU each for the block."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(loops)]
    try:
        time.sleep(1.0)
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def jobs_table() -> list[str]:
    """The table's lines: each batch quiet and loaded, with each --jobs setting."""
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        refs, folders = d / "refs", d / "folders"
        refs.mkdir()
        for name, src in (("a", ABEEZEE / "H.png"), ("b", ABEEZEE / "O.png"), ("c", ROOT / "examples" / "reference" / "R.png")):
            shutil.copy(src, refs / f"{name}.png")
            (folders / name).mkdir(parents=True)
            for c in "ABCDEFGHIJKLM":
                shutil.copy(ABEEZEE / f"{c}.png", folders / name / f"{c}.png")
        g2v = [sys.executable, "-m", "glyph2vec", "-q"]
        jobs = {"style-transfer --each (3 references, 186 glyphs)": g2v + ["style-transfer", "--each", str(refs)],
                "vectorize --each (3 folders of 13 capitals, 39 glyphs)": g2v + ["vectorize", "--each", str(folders)]}
        lines = ["| batch | machine | --jobs 1 | --jobs 2 | default | `import torch` |", "|---|---|---|---|---|---|"]
        for name, args in jobs.items():
            for load, loops in (("quiet", 0), ("loaded (2 busy loops)", 2)):
                with _busy(loops):
                    torch_s = _seconds([sys.executable, "-c", "import torch"], d)
                    row = []
                    for k, setting in enumerate(SETTINGS):
                        out = d / f"out-{k}"
                        shutil.rmtree(out, ignore_errors=True)
                        row.append(_seconds(args + ["-o", str(out)] + setting, d))
                cells = " | ".join(f"{s:.1f} s ({s / torch_s:.1f}x)" for s in row)
                lines.append(f"| {name} | {load} | {cells} | {torch_s:.2f} s |")
    return lines


def bench_jobs(lines: list[str]) -> None:
    t = time.time()
    table = jobs_table()
    lines += ["## Batch workers", "",
              f"`make bench ONLY=jobs` (`benchmarks/jobs.py`, {time.time() - t:.0f} s): a batch's `--jobs` by its time, each "
              "a whole process on this machine, quiet and beside two busy loops (a loaded 2-core machine), each figure "
              "beside `python -c \"import torch\"` measured in the same conditions. The default is one worker per "
              "60 glyphs to make, at most one a CPU (`jobs.batch.default_jobs`); a worker's start (a fresh interpreter "
              "loading torch and the models) is what small fonts do not pay back.", "", *table, ""]


if __name__ == "__main__":
    print("\n".join(jobs_table()))
