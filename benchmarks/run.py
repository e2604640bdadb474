"""``make bench``: measure speed and quality and write BENCHMARKS.md (not part of the installed tool).

    python -m benchmarks.run [--out BENCHMARKS.md] [--corpus ../shared/fonts] [--glyphs 260] [--skip PART ...]
                             [--only PART ...]

Run from the repository root. The parts (backend, dataset, model, outlines, fonts, inputs, large,
sheets, transfer, generated, ufo, fontbakery, fuzz, startup, batch, structure, drawings, templates, family, whole,
hostile, jobs, marks, profile) live in the
modules of this folder
(``generated`` in outlines, ``ufo`` and ``fontbakery`` in fonts); sections whose inputs are missing (the
corpus, the datasets) are reported as skipped, and ``--skip`` keeps a part's previous sections.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

from glyph2vec import __version__


#: Each part of the bench and the headings of the sections it writes (what ``--skip`` keeps).
PARTS = {
    "backend": ("## Back end",),
    "dataset": ("## Dataset build",),
    "model": ("## Reconstruction model",),
    "outlines": ("## Outline quality", "## vectorize per character subset"),
    "fonts": ("## Written fonts", "## Kerning"),
    "inputs": ("## Inputs made the way users make them",),
    "large": ("## Large drawings and scans",),
    "sheets": ("## Alphabet sheets",),
    "transfer": ("## One-shot style transfer",),
    "generated": ("## Generated outlines",),
    "ufo": ("## UFO sources",),
    "fontbakery": ("## fontbakery",),
    "fuzz": ("## Fuzzing",),
    "startup": ("## Start-up and whole runs",),
    "batch": ("## Batches",),
    "structure": ("## Typeface structure",),
    "drawings": ("## Reference drawings",),
    "templates": ("## Handwriting templates",),
    "family": ("## Families",),
    "whole": ("## Whole letters",),
    "hostile": ("## Hostile inputs",),
    "jobs": ("## Batch workers",),
    "marks": ("## Punctuation placement",),
    "profile": ("## Profile",),
}


def previous_sections(path: Path) -> dict[str, str]:
    """The ``## `` sections of an earlier BENCHMARKS.md, by heading line."""
    if not path.exists():
        return {}
    out, head = {}, None
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            head = line
            out[head] = []
        elif head is not None:
            out[head].append(line)
    return {h: "\n".join(body).strip("\n") for h, body in out.items()}


def keep_previous(lines: list[str], previous: dict[str, str], part: str) -> None:
    """A skipped part's sections as the previous run wrote them (their first line says when they were
    measured, :data:`MEASURED`)."""
    for prefix in PARTS[part]:
        for head, body in previous.items():
            if head.startswith(prefix):
                lines += [head, "", body, ""]


#: The line under a section's heading that says when and how it was measured (kept with the section when a
#: later run skips its part).
MEASURED = "*Measured {date} by `make bench ONLY={part}`, glyph2vec {version}, on {machine}.*"


def mark_measured(lines: list[str], start: int, part: str, measured: dict) -> None:
    """Under each ``## `` heading a part wrote (from ``lines[start]``), the line saying when and how it was
    measured."""
    k = start
    while k < len(lines):
        if lines[k].startswith("## "):
            lines[k + 1:k + 1] = ["", MEASURED.format(part=part, **measured)]
            k += 2
        k += 1


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("BENCHMARKS.md"))
    ap.add_argument("--corpus", type=Path, default=Path("../shared/fonts"))
    ap.add_argument("--data", type=Path, default=Path("data/val.npz"))
    ap.add_argument("--hires", type=Path, default=Path("data/val256.npz"))
    ap.add_argument("--glyphs", type=int, default=260)
    ap.add_argument("--refine", type=int, nargs="*", default=[10, 20, 50, 100])
    ap.add_argument("--vae", type=Path, nargs="*",
                    default=[Path("runs/baselines/vae-beta1.pt"), Path("runs/baselines/vae-beta0.001.pt")])
    ap.add_argument("--skip", nargs="*", default=[], choices=list(PARTS),
                    help="parts not measured this run: their sections are kept from the previous --out, marked so")
    ap.add_argument("--only", nargs="*", default=None, choices=list(PARTS),
                    help="the parts measured this run (every other part is kept, as with --skip)")
    ap.add_argument("--transfer", type=Path, default=Path("glyph2vec/weights/transfer.pt"))
    a = ap.parse_args(argv)
    if a.only is not None:
        a.skip = [p for p in PARTS if p not in a.only]
    import torch

    # imported here, not at the top: a worker the jobs spawn imports this module as its parent's main, and
    # should import no more than a user's ``glyph2vec`` command does (no torch, no benchmark)
    from benchmarks import (backend, batch, dataset, drawings, family, fonts, fuzz, hostile, inputs, jobs, large,
                            marks, model, outlines, profile, sheets, startup, structure, templates, transfer, whole)

    previous = previous_sections(a.out)
    machine = (f"{platform.machine()} with {os.cpu_count()} cores, torch {torch.__version__} "
               f"({torch.get_num_threads()} threads), "
               + (f"GPU {torch.cuda.get_device_name(0)}" if torch.cuda.is_available() else "no GPU"))
    measured = {"date": time.strftime("%Y-%m-%d"), "version": __version__, "machine": machine}
    lines = ["# Benchmarks", "",
             "Written by `make bench` (`python -m benchmarks.run`; `make bench ONLY=\"part ...\"` measures those parts "
             "and keeps every other section as it was). Each section says on its first line when, by which command "
             "and on what machine it was measured; its speed figures stand beside `python -c \"import torch\"` "
             "measured in the same run.", ""]
    from glyph2vec.models.recon import ReconModel
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import default_checkpoint

    recon = load_checkpoint(default_checkpoint(), ReconModel)[0]

    def model_part():
        model.bench_model(lines, a.data, a.hires, a.glyphs, a.refine, a.vae, a.corpus)

    def transfer_part():
        transfer.bench_transfer(lines, a.transfer, default_checkpoint())

    runs = {
        "backend": lambda: backend.bench_backend(lines),
        "dataset": lambda: dataset.bench_dataset(lines, a.corpus),
        "model": model_part,
        "outlines": lambda: (outlines.bench_outlines(lines, recon, a.data, a.hires),
                             outlines.bench_subsets(lines, recon)),
        "fonts": lambda: (fonts.bench_fonts(lines, recon, a.transfer, a.data, a.corpus),
                          fonts.bench_kerning(lines, recon)),
        "inputs": lambda: inputs.bench_inputs(lines, recon, a.transfer),
        "large": lambda: large.bench_large(lines, recon, a.corpus),
        "sheets": lambda: sheets.bench_sheets(lines, recon, a.corpus),
        "transfer": transfer_part,
        "generated": lambda: outlines.bench_generated(lines, recon, a.transfer),
        "ufo": lambda: fonts.bench_ufo(lines, a.transfer),
        "fontbakery": lambda: fonts.bench_fontbakery(lines, a.transfer),
        "fuzz": lambda: fuzz.bench_fuzz(lines),
        "startup": lambda: startup.bench_startup(lines),
        "batch": lambda: batch.bench_batch(lines, a.corpus),
        "structure": lambda: structure.bench_structure(lines, a.corpus),
        "drawings": lambda: drawings.bench_drawings(lines, a.corpus),
        "templates": lambda: templates.bench_templates(lines, recon, a.corpus),
        "family": lambda: family.bench_family(lines, a.corpus),
        "whole": lambda: whole.bench_whole(lines, a.transfer),
        "hostile": lambda: hostile.bench_hostile(lines),
        "jobs": lambda: jobs.bench_jobs(lines),
        "marks": lambda: marks.bench_marks(lines, a.corpus),
        "profile": lambda: profile.bench_profile(lines, a.corpus),
    }
    for part, run in runs.items():
        t = time.time()
        if part in a.skip:
            keep_previous(lines, previous, part)
            continue
        start = len(lines)
        run()
        mark_measured(lines, start, part, measured)
        print(f"{part}: {time.time() - t:.0f} s", flush=True)
    # sections no part writes (hand-written ones, such as "Measured choices") are kept as they were, at the end
    for head, body in previous.items():
        if not any(head.startswith(prefix) for heads in PARTS.values() for prefix in heads):
            lines += [head, "", body, ""]
    a.out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
