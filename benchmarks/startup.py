"""How fast the command line answers, and what whole runs cost, beside ``import torch`` in the same run."""

from __future__ import annotations

import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Runs of each command; the median is reported.
RUNS = 5
#: Runs of the whole jobs (slower; the median of these).
JOB_RUNS = 3


def _seconds(args: list[str], runs: int, cwd: Path | None = None) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        r = subprocess.run(args, capture_output=True, text=True, cwd=cwd)
        times.append(time.perf_counter() - t)
        if r.returncode != 0:
            raise RuntimeError(f"{' '.join(args)}: {r.stderr.strip()[-300:]}")
    return statistics.median(times)


def bench_startup(lines: list[str]) -> None:
    exe = shutil.which("glyph2vec")
    cli = [exe] if exe else [sys.executable, "-m", "glyph2vec"]
    torch_s = _seconds([sys.executable, "-c", "import torch"], RUNS)
    rows = [("`glyph2vec --version`", _seconds(cli + ["--version"], RUNS)),
            ("`glyph2vec --help`", _seconds(cli + ["--help"], RUNS)),
            ("`glyph2vec style-transfer --help`", _seconds(cli + ["style-transfer", "--help"], RUNS)),
            ("`glyph2vec train latent --help`", _seconds(cli + ["train", "latent", "--help"], RUNS))]
    no_torch = subprocess.run([sys.executable, "-c", "import sys; from glyph2vec.cli import main\n"
                               "from click.testing import CliRunner\n"
                               "CliRunner().invoke(main, ['--version']); print('torch' in sys.modules)"],
                              capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        jobs = [(f"README's main command: `style-transfer examples/reference/R.png -o font.ttf` ({_glyphs()} glyphs)",
                 cli + ["-q", "style-transfer", "examples/reference/R.png", "-o", str(d / "f.ttf"), "--force"]),
                ("`vectorize examples/abeezee -o DIR --font f.ttf` (26 glyphs, 64×64)",
                 cli + ["-q", "vectorize", "examples/abeezee", "-o", str(d / "v"), "--font", str(d / "v.ttf"),
                        "--force"])]
        job_rows = [(name, _seconds(args, JOB_RUNS)) for name, args in jobs]
    torch_after = _seconds([sys.executable, "-c", "import torch"], RUNS)
    ref = (torch_s + torch_after) / 2
    lines += ["## Start-up and whole runs", "",
              f"Each command {RUNS} times (whole jobs {JOB_RUNS}), the median, as a user runs them (the installed "
              f"`glyph2vec` script, a fresh process each time); beside `python -c \"import torch\"` in the same run: "
              f"{torch_s:.2f} s before and {torch_after:.2f} s after (their mean {ref:.2f} s is the ratio's "
              f"base). `--version` leaves torch unimported: {no_torch == 'False'}. Command: `make bench ONLY=startup`.",
              "", "| command | seconds | × `import torch` |", "|---|---|---|"]
    lines += [f"| {name} | {s:.3f} | {s / ref:.2f}× |" for name, s in rows + job_rows]
    lines += ["", "Targets (issue: portability): `--version` ≤ 0.3 s and ≤ 15% of `import torch`; the whole jobs "
              "within 10% of before the workers were spawned (1.93× `import torch` for the folder, 3.74× for the "
              "main command, measured on another machine; this session's A/B on one machine is in the session "
              "notes).", ""]


def _glyphs() -> int:
    """The glyphs the README's main command writes: every character of the shipped transfer model."""
    from glyph2vec.models.checkpoint import read_blob
    from glyph2vec.models.inference import default_transfer_checkpoint

    return len(read_blob(default_transfer_checkpoint())["config"]["chars"])
