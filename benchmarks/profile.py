"""Where the time of ``vectorize`` and of the README's main command goes: each run in process on one CPU
(no outline workers, so that the profiler sees every glyph), under ``cProfile``, stage by stage (the job's
own timings) and function by function (the ten of glyph2vec's own with the most cumulative and the most own
time). Inputs: the 26 capitals of seeded val fonts drawn at a cap height of 400 px, clean and as scans
(``benchmarks/large.py``), and rendered on the 64x64 canvas; the README's reference R.

    make bench ONLY=profile     (or: python -m benchmarks.profile [--fonts 2], which prints the section)
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).parent.parent
#: Fonts profiled (seeded val fonts, the first of benchmarks.large's seeded list): the ranking of the
#: functions is what the profile is for, and two fonts give it in about a minute.
PROFILE_FONTS = 2
#: Functions listed per table.
TOP = 10
#: Whose functions are listed.
PACKAGE = "glyph2vec"


def _folders(corpus: Path, tmp: Path, n_fonts: int) -> dict[str, list[Path]]:
    """{input kind: image paths}: each seeded font's capitals at 400 px (clean, scan) and on the 64 canvas."""
    from PIL import Image

    from benchmarks.large import UPPER, draw, scan, seeded_fonts
    from benchmarks.measures import true_outline
    from glyph2vec.fonts.read import open_font_path, render_font

    kinds: dict[str, list[Path]] = {"400 px clean": [], "400 px scan": [], "64x64": []}
    for fi, font in enumerate(seeded_fonts(corpus)[:n_fonts]):
        canvas = render_font(open_font_path(font), UPPER, 64)
        for name in kinds:
            (tmp / name / str(fi)).mkdir(parents=True)
        for ci, c in enumerate(UPPER):
            clean = draw(*true_outline(font, c), 400)
            for name, gray in (("400 px clean", clean), ("400 px scan", scan(clean, 400, 1357 + 1000 * fi + ci))):
                path = tmp / name / str(fi) / f"{c}.png"
                Image.fromarray(np.uint8(np.round(gray * 255))).save(path)
                kinds[name].append(path)
            path = tmp / "64x64" / str(fi) / f"{c}.png"
            Image.fromarray(np.asarray(canvas.images[ci], np.uint8)).save(path)
            kinds["64x64"].append(path)
    return kinds


def _top(stats: pstats.Stats, key: int, n: int = TOP) -> list[tuple[str, float, float, int]]:
    """The package's own functions with the most ``key`` time (2: own, 3: cumulative): (name, own s,
    cumulative s, calls)."""
    rows = []
    for (path, line, name), (_, calls, own, cum, _) in stats.stats.items():
        if f"/{PACKAGE}/" in path:
            module = path.split(f"/{PACKAGE}/", 1)[1].removesuffix(".py").replace("/", ".")
            rows.append((f"{module}.{name}", own, cum, calls))
    rows.sort(key=lambda r: -r[key - 1])
    return rows[:n]


def _table(rows, glyphs: int) -> list[str]:
    out = ["| function | own s | cumulative s | ms a glyph (cumulative) | calls |", "|---|---|---|---|---|"]
    out += [f"| `{name}` | {own:.2f} | {cum:.2f} | {1000 * cum / glyphs:.1f} | {calls} |"
            for name, own, cum, calls in rows]
    return out


def profile_runs(corpus: Path, n_fonts: int = PROFILE_FONTS) -> list[str]:
    """The section's lines."""
    from glyph2vec.jobs.transfer import StyleTransferJob, run_style_transfer
    from glyph2vec.jobs.vectorize import vectorize
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import default_checkpoint, use_threads
    from glyph2vec.models.recon import ReconModel

    from glyph2vec import parallel

    use_threads(1)
    parallel.usable_cpus = lambda: 1  # one CPU: no outline workers, every glyph fitted where the profiler sees it
    recon = load_checkpoint(default_checkpoint(), ReconModel)[0]
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        kinds = _folders(corpus, tmp, n_fonts)
        (tmp / "out").mkdir()
        runs = {}
        for name, paths in kinds.items():
            by_font = {}
            for p in paths:
                by_font.setdefault(p.parent, []).append(p)

            def run(by_font=by_font, name=name):
                timings = {}
                for k, (folder, ps) in enumerate(sorted(by_font.items())):
                    report = vectorize(recon, ps, tmp / "out" / name / str(k), font=tmp / "out" / f"{name}-{k}.ttf",
                                       force=True)
                    for stage, s in report.timings.items():
                        timings[stage] = timings.get(stage, 0.0) + s
                return timings, len(paths)

            runs[f"vectorize, {name} ({n_fonts} fonts x 26 capitals)"] = run
        ref = ROOT / "examples" / "reference" / "R.png"

        def main_command():
            report = run_style_transfer(StyleTransferJob(refs=(ref,), output=tmp / "font.ttf", force=True))
            return dict(report.timings), report.glyphs

        runs[f"the README's main command (style-transfer examples/reference/R.png, {_glyphs()} glyphs)"] = main_command
        for title, run in runs.items():
            profiler = cProfile.Profile()
            t = time.perf_counter()
            profiler.enable()
            timings, glyphs = run()
            profiler.disable()
            wall = time.perf_counter() - t
            stats = pstats.Stats(profiler)
            stages = ", ".join(f"{k} {1000 * v / glyphs:.0f}" for k, v in timings.items())
            lines += [f"### {title}", "",
                      f"{wall:.1f} s under the profiler, {1000 * wall / glyphs:.0f} ms a glyph; by stage, ms a glyph: "
                      f"{stages}.", "", "Most cumulative time:", "", *_table(_top(stats, 3), glyphs), "",
                      "Most own time:", "", *_table(_top(stats, 2), glyphs), ""]
    return lines


#: Whole-process runs of the start-up breakdown (the best is reported).
STARTUP_RUNS = 3
#: The imports whose cumulative time the start-up breakdown lists (``python -X importtime``).
STARTUP_IMPORTS = ("torch", "numpy", "scipy", "skimage", "PIL", "fontTools", "pathops", "click",
                   "glyph2vec.models.inference", "glyph2vec.jobs.vectorize")
#: The job's own imports, first made by the command (the outline worker imports neither): torch and the models
#: under the first, the back end and the job under the second.
JOB_IMPORTS = ("glyph2vec.models.inference", "glyph2vec.jobs.vectorize")


def _best_of(cmd: list[str], runs: int = STARTUP_RUNS) -> float:
    import subprocess
    import sys

    best = float("inf")
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run([sys.executable, *cmd], check=True, capture_output=True)
        best = min(best, time.perf_counter() - t)
    return best


def startup_breakdown() -> list[str]:
    """Where a small job's seconds go, as a whole process: the README's 64x64 folder of 26 capitals
    (``vectorize examples/abeezee``) beside ``python -c "import torch"`` in the same sitting, its job's stages
    (``-vv``), its imports (``python -X importtime``), the checkpoint's load, and what is left (the
    interpreter's start and end, the outline worker's spawn)."""
    import re
    import subprocess
    import sys

    folder = ROOT / "examples" / "abeezee"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)

        def job(k: str) -> list[str]:
            return ["-m", "glyph2vec", "-q", "vectorize", str(folder), "-o", str(tmp / k), "--font",
                    str(tmp / f"{k}.ttf"), "--force"]

        torch_s = _best_of(["-c", "import torch"])
        whole = _best_of(job("a"))
        torch_after = _best_of(["-c", "import torch"])
        verbose = subprocess.run([sys.executable, *job("b")[:2], "-vv", *job("b")[3:]], check=True,
                                 capture_output=True, text=True).stderr
        stages = dict((k, float(v)) for k, v in re.findall(r"(\S+) (\d+\.\d+) s", verbose.split("stages:")[-1]))
        imports = subprocess.run([sys.executable, "-X", "importtime", *job("c")], check=True, capture_output=True,
                                 text=True).stderr
        cumulative = {}
        for line in imports.splitlines():
            parts = [p.strip() for p in line.removeprefix("import time:").split("|")]
            if len(parts) == 3 and parts[2] in STARTUP_IMPORTS and parts[1].isdigit():
                cumulative.setdefault(parts[2], int(parts[1]) / 1e6)
        load = subprocess.run([sys.executable, "-c",
                               "import time; from glyph2vec.models.checkpoint import load_checkpoint; "
                               "from glyph2vec.models.inference import default_checkpoint; "
                               "from glyph2vec.models.recon import ReconModel; t = time.perf_counter(); "
                               "load_checkpoint(default_checkpoint(), ReconModel); print(time.perf_counter() - t)"],
                              check=True, capture_output=True, text=True).stdout
    base = (torch_s + torch_after) / 2
    total_imports = sum(cumulative.get(name, 0.0) for name in JOB_IMPORTS)
    rest = whole - total_imports - sum(stages.values()) - float(load)
    rows = ["| part | seconds | × `import torch` |", "|---|---|---|",
            f"| the whole process (best of {STARTUP_RUNS}) | **{whole:.2f}** | **{whole / base:.2f}×** |",
            f"| `python -c \"import torch\"` (best of {STARTUP_RUNS}, before / after) | {torch_s:.2f} / {torch_after:.2f} "
            "| 1 |"]
    rows += [f"| import `{name}` (cumulative, under `-X importtime`) | {cumulative[name]:.2f} | "
             f"{cumulative[name] / base:.2f}× |" for name in STARTUP_IMPORTS if cumulative.get(name, 0) >= 0.005]
    rows += [f"| the job's stage `{k}` | {v:.2f} | {v / base:.2f}× |" for k, v in stages.items()]
    rows += [f"| the checkpoint's load | {float(load):.3f} | {float(load) / base:.3f}× |",
             f"| the rest: the interpreter's start and end, the command line, the outline worker's spawn "
             f"(the whole, less the job's two imports, stages and load) | {rest:.2f} | {rest / base:.2f}× |"]
    return ["### Start-up: a 64×64 folder of 26 capitals as a whole process", "",
            f"`python -m glyph2vec -q vectorize examples/abeezee -o DIR --font f.ttf`, beside `python -c \"import "
            f"torch\"` measured just before and after it (their mean {base:.2f} s is the ratio's base); the imports "
            "are nested (each counts what was first imported under it, so numpy is in torch's figure; "
            "`glyph2vec.models.inference` holds torch, `glyph2vec.jobs.vectorize` the rest of the job's imports; the "
            "outline worker's imports, made at the same time in its own process, are not counted; `-X importtime` "
            "slows them a little). "
            "Target (issue 50): the whole process ≤ 1.8× `import torch`.", "", *rows, ""]


def bench_profile(lines: list[str], corpus: Path) -> None:
    if not (corpus / "val").is_dir():
        lines += ["## Profile", "", f"Skipped: no corpus at {corpus}.", ""]
        return
    t = time.time()
    body = profile_runs(corpus)
    lines += ["## Profile", "",
              f"`make bench ONLY=profile` (`benchmarks/profile.py`, {time.time() - t:.0f} s): each run in process on one "
              "CPU under `cProfile` (no outline workers, so that every glyph is seen; the profiler's own cost makes "
              "every figure larger than the unprofiled runs of \"Large drawings and scans\", the ranking is what "
              "counts). Stages are the jobs' own timings; functions are glyph2vec's own.", "", *body,
              *startup_breakdown()]


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", type=Path, default=Path("../shared/fonts"))
    ap.add_argument("--fonts", type=int, default=PROFILE_FONTS)
    a = ap.parse_args()
    print("\n".join(profile_runs(a.corpus, a.fonts)))


def _glyphs() -> int:
    """The glyphs the README's main command writes: every character of the shipped transfer model."""
    from glyph2vec.models.checkpoint import read_blob
    from glyph2vec.models.inference import default_transfer_checkpoint

    return len(read_blob(default_transfer_checkpoint())["config"]["chars"])
