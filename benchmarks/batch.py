"""Batches: 40 seeded val fonts as 40 folders of their 62 letters drawn at a cap height of 100 px, and
as 40 references (one seeded capital each); ``vectorize --each`` and ``style-transfer --each`` against
a shell loop of single calls over the same inputs: whole-process time, fonts a minute, peak memory of
the process tree, and whether the fonts are the same bytes."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

#: Fonts in the bench, their seed (for the fonts and the reference letters), the drawing's cap height (px).
N_FONTS = 40
SEED = 2468
CAP_PX = 100
ALNUM = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
#: Small fonts: this many of the bench's folders cut to their capitals (the batch's own cost shows most where a
#: font is little work).
SMALL_FONTS = 12
UPPER = ALNUM[:26]
#: Interval of the memory sampler, seconds.
SAMPLE_S = 0.05


def _fonts(corpus: Path, n: int) -> list[Path]:
    """``n`` seeded val fonts that have all 62 letters and digits."""
    from fontTools.ttLib import TTFont

    fonts = sorted((corpus / "val").glob("*.[ot]tf"))
    order = np.random.default_rng(SEED).permutation(len(fonts))
    out = []
    for i in order:
        cmap = TTFont(str(fonts[i]), lazy=True).getBestCmap() or {}
        if all(ord(c) in cmap for c in ALNUM):
            out.append(fonts[i])
        if len(out) == n:
            break
    return sorted(out)


def _draw_inputs(fonts: list[Path], folders: Path, refs: Path) -> None:
    """Each font as a folder of its 62 glyphs drawn at CAP_PX, and one seeded capital of it as the only
    reference in a folder of its own (the file named after its letter)."""
    from PIL import Image

    from benchmarks.large import draw
    from benchmarks.measures import true_outline
    from glyph2vec.files import file_stem

    rng = np.random.default_rng(SEED)
    for f in fonts:
        (folders / f.stem).mkdir(parents=True)
        for c in ALNUM:
            rec, units = true_outline(str(f), c)
            Image.fromarray(np.uint8(np.round(draw(rec, units, CAP_PX) * 255))).save(
                folders / f.stem / f"{file_stem(c)}.png")
        ref = ALNUM[int(rng.integers(26))]
        (refs / f.stem).mkdir(parents=True)
        (refs / f.stem / f"{file_stem(ref)}.png").write_bytes((folders / f.stem / f"{file_stem(ref)}.png").read_bytes())


def _tree_rss(root: int) -> int:
    """Resident memory of a process and all its descendants, bytes (Linux /proc; the bench only)."""
    parents, rss = {}, {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                parents[int(d)] = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{d}/statm") as f:
                rss[int(d)] = int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        except (OSError, IndexError, ValueError):
            continue
    tree, grew = {root}, True
    while grew:
        more = {p for p, pp in parents.items() if pp in tree} - tree
        grew = bool(more)
        tree |= more
    return sum(rss.get(p, 0) for p in tree)


def _run(cmds: list[list[str]], env: dict, ok: tuple = (0,)) -> tuple[float, list[tuple[float, int]]]:
    """Run the commands one after another: (seconds in all, [(time, memory of the process tree)]); an exit
    status not in ``ok`` stops the bench."""
    samples = []
    t0 = time.perf_counter()
    for cmd in cmds:
        p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        done = threading.Event()

        def sample():
            while not done.is_set():
                samples.append((time.perf_counter() - t0, _tree_rss(p.pid)))
                time.sleep(SAMPLE_S)

        th = threading.Thread(target=sample)
        th.start()
        _, err = p.communicate()
        done.set()
        th.join()
        if p.returncode not in ok:
            raise RuntimeError(f"{' '.join(cmd[:6])}...: {err.decode()[-400:]}")
    return time.perf_counter() - t0, samples


def _same_bytes(a: Path, b: Path, names: list[str], suffix: str) -> int:
    """How many of the fonts written on both sides are the same bytes."""
    both = [n for n in names if (a / f"{n}{suffix}").exists() and (b / f"{n}{suffix}").exists()]
    return sum((a / f"{n}{suffix}").read_bytes() == (b / f"{n}{suffix}").read_bytes() for n in both)


def _written(d: Path, names: list[str], suffix: str) -> int:
    return sum((d / f"{n}{suffix}").exists() for n in names)


def measure(corpus: Path, n_fonts: int = N_FONTS) -> dict:
    from glyph2vec.files import file_stem

    cli = [sys.executable, "-m", "glyph2vec", "-q"]
    env = {**os.environ, "SOURCE_DATE_EPOCH": "1700000000"}
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fonts = _fonts(corpus, n_fonts)
        names = [f.stem for f in fonts]
        _draw_inputs(fonts, tmp / "folders", tmp / "refs")
        small = names[:SMALL_FONTS]
        for n in small:
            (tmp / "caps" / n).mkdir(parents=True)
            for c in UPPER:
                name = f"{file_stem(c)}.png"
                (tmp / "caps" / n / name).write_bytes((tmp / "folders" / n / name).read_bytes())
        torch_s = min(_run([[sys.executable, "-c", "import torch"]], env)[0] for _ in range(3))
        for job, src, fam in (("vectorize", tmp / "folders", "Glyph2vec"),
                              ("style-transfer", tmp / "refs", "Glyph2vec Transfer"),
                              ("vectorize", tmp / "caps", "Glyph2vec")):
            names = small if src.name == "caps" else [f.stem for f in fonts]
            key = f"{job} (capitals)" if src.name == "caps" else job
            loop_dir, each_dir = tmp / f"{key}-loop", tmp / f"{key}-each"
            loop_dir.mkdir()
            if job == "vectorize":
                loop = [cli + [job, str(src / n), "-o", str(loop_dir / n), "--font", str(loop_dir / f"{n}.ttf"),
                               "--family", f"{fam} {n}"] for n in names]
            else:
                loop = [cli + [job, str(next((src / n).iterdir())), "-o", str(loop_dir / f"{n}.ttf"),
                               "--family", f"{fam} {n}"] for n in names]
            # a reference style-transfer refuses (a stencil, an inline letter) fails alike on both sides (exit 1)
            ok = (0,) if job == "vectorize" else (0, 1)
            loop_s, loop_mem = _run(loop, env, ok)
            each_s, each_mem = _run([cli + [job, "--each", str(src), "-o", str(each_dir)]], env, ok)
            half = each_s / 2
            out[key] = {"loop_s": loop_s, "each_s": each_s, "loop_peak": max(m for _, m in loop_mem),
                        "each_peak": max(m for _, m in each_mem),
                        "each_peak_first_half": max(m for t, m in each_mem if t <= half),
                        "each_peak_second_half": max(m for t, m in each_mem if t > half),
                        "same": _same_bytes(loop_dir, each_dir, names, ".ttf"), "fonts": len(names),
                        "written": (_written(loop_dir, names, ".ttf"), _written(each_dir, names, ".ttf"))}
        out["torch_s"] = torch_s
        out["cpus"] = os.cpu_count()
    return out


def bench_batch(lines: list[str], corpus: Path, n_fonts: int = N_FONTS) -> None:
    if not (corpus / "val").exists():
        lines += ["## Batches", "", f"*(skipped: no corpus at {corpus})*", ""]
        return
    m = measure(corpus, n_fonts)
    gib = 1024 ** 3
    lines += ["## Batches", "",
              f"{m['vectorize']['fonts']} seeded val fonts (seed {SEED}, those with all 62 letters and digits), each "
              f"as a folder of its 62 glyphs drawn at a cap height of {CAP_PX} px, and each as one seeded capital "
              "(a folder of one reference). One call with `--each` (default `--jobs`: the "
              f"{m['cpus']} CPUs) against a shell loop of single calls over the same inputs, each call a fresh process "
              f"as a user's loop runs them; and {SMALL_FONTS} of the folders cut to their 26 capitals (small fonts, where "
              "a batch's own cost weighs most), vectorized the same two ways, each call a fresh process "
              "as a user's loop runs them. Peak memory: the resident memory of the whole process tree (the batch's "
              f"workers included), sampled every {SAMPLE_S * 1000:.0f} ms. `python -c \"import torch\"` took "
              f"{m['torch_s']:.2f} s in the same run. Command: `make bench ONLY=batch`.", "",
              "| job | loop of single calls | `--each` | `--each` / loop | fonts a minute (loop → `--each`) "
              "| peak memory (loop → `--each`) | `--each` peak, first half → second half of the run "
              "| fonts the same bytes |", "|---|---|---|---|---|---|---|---|"]
    labels = {"vectorize": "`vectorize`", "style-transfer": "`style-transfer`",
              "vectorize (capitals)": f"`vectorize`, {SMALL_FONTS} fonts of 26 capitals"}
    for job, row in ((j, m[j]) for j in labels):
        n = row["fonts"]
        lines.append(f"| {labels[job]} | {row['loop_s']:.1f} s ({row['loop_s'] / n / m['torch_s']:.2f}× `import torch` a font)"
                     f" | {row['each_s']:.1f} s ({row['each_s'] / n / m['torch_s']:.2f}× a font) "
                     f"| {row['each_s'] / row['loop_s']:.2f} | {60 * n / row['loop_s']:.1f} → "
                     f"{60 * n / row['each_s']:.1f} | {row['loop_peak'] / gib:.2f} → {row['each_peak'] / gib:.2f} GiB "
                     f"| {row['each_peak_first_half'] / gib:.2f} → {row['each_peak_second_half'] / gib:.2f} GiB "
                     f"| {row['same']} of {n}" + (f" ({row['written'][0]} and {row['written'][1]} written: the others "
                                                   "refused alike)" if min(row["written"]) < n else "") + " |")
    lines += ["", "Target (issue: batch conversion): `--each` in at most half the loop's time, the same fonts byte for "
              "byte (`SOURCE_DATE_EPOCH` set; glyph2vec's fonts carry a fixed timestamp anyway), and memory that does "
              "not grow with the batch (each worker holds one set of models; the second half's peak is not above the "
              "first's).", ""]
