"""``make bench``: measure speed and quality and write BENCHMARKS.md.

    python -m glyph2vec.bench [--out BENCHMARKS.md] [--corpus ../shared/fonts] [--glyphs 260]

Sections whose inputs are missing (the corpus, the datasets) are reported as skipped.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import __version__

PEAK_MEMORY_SNIPPET = """
import sys
from glyph2vec import raster
from glyph2vec.curves import example_shapes

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1])

P = example_shapes()["O"]
raster.render(P, 64)
open("/proc/self/clear_refs", "w").write("5")  # reset the peak (VmHWM) to the current RSS
base = status("VmRSS")
raster.render(P, int(sys.argv[1]))
print(base, status("VmHWM"))
"""


def _best_of(fn, n=3):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def bench_backend(lines: list[str]) -> None:
    from fontTools.ttLib import TTFont

    from . import raster
    from .curves import Curves, example_shapes
    from .fontio import font_coverage, glyph_outline
    from .pipeline import export

    shapes = example_shapes()
    lines += ["## Back end (analytic shapes of `examples/shapes.json`)", "",
              "Command: `python -m glyph2vec.bench` (this section: `bench_backend`).", "",
              "| measure | value |", "|---|---|"]
    for size in (512, 2048, 4096):
        t = _best_of(lambda: raster.render(shapes["O"], size), 3 if size < 4096 else 1)
        lines.append(f"| render one glyph (ring O) at {size}×{size}, anti-aliased | {t:.2f} s |")
    out = subprocess.run([sys.executable, "-c", PEAK_MEMORY_SNIPPET, "4096"], capture_output=True, text=True,
                         check=True).stdout.split()
    base, peak = int(out[0]) / 1024, int(out[1]) / 1024
    lines.append(f"| peak resident memory rendering 4096×4096 | {peak:.0f} MiB for the process, "
                 f"{peak - base:.0f} MiB above it after imports (torch) |")
    times = []
    glyph_outline(shapes["O"])  # warm-up (first torch and scipy calls)
    for ch, P in shapes.items():
        times.append(_best_of(lambda: glyph_outline(P, char=ch), 3))
    lines.append(f"| contour + fit + overlap removal per glyph (grid of pitch 2/512 over the ink) | "
                 f"{1000 * np.mean(times):.0f} ms mean, {1000 * max(times):.0f} ms max |")
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.ttf"
        export(Curves(shapes), path)
        font = TTFont(str(path))
        from .convention import DEFAULT as c
        ious, pts = [], []
        for ch, P in shapes.items():
            o = glyph_outline(P, char=ch)  # spaced as the font spaces it
            s = c.units_per_field
            win = (o.x_shift - s, s * (c.baseline_y - 1), o.x_shift + s, s * (c.baseline_y + 1))
            a = font_coverage(path, ch, 512, win) > 0.5
            b = raster.coverage(P, 512) > 0.5
            ious.append((ch, float((a & b).sum() / (a | b).sum())))
            g = font["glyf"][font.getBestCmap()[ord(ch)]]
            coords, _, flags = g.getCoordinates(font["glyf"])
            on = int(sum(f & 1 for f in flags))
            pts.append((ch, on, len(flags) - on))
    lines.append("| IoU of the exported TTF (FreeType, 512²) vs the exact field | "
                 + ", ".join(f"{ch} {v:.4f}" for ch, v in ious) + " |")
    lines.append("| on-curve / off-curve points per glyph (TTF) | "
                 + ", ".join(f"{ch} {a}/{b}" for ch, a, b in pts) + " |")
    lines.append("")


def bench_dataset(lines: list[str], corpus: Path) -> None:
    from .dataset import build_dataset, collect_font_paths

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


def training_cost_text(cost: dict) -> str:
    """One line from a checkpoint's ``training_cost`` record (all stages of its training)."""
    bound = "≤ " if cost.get("cpu_is_bound") else ""
    return (f"{len(cost['stages'])} training stages, {sum(s['steps'] for s in cost['stages'])} steps, "
            f"{cost['wall_s'] / 3600:.1f} h wall, {bound}{cost['cpu_s'] / 3600:.2f} CPU-hours in all")


def bench_model(lines: list[str], data: Path, hires: Path, glyphs: int, refine_steps: list[int],
                vaes: list[Path], corpus: Path) -> tuple[dict, dict] | None:
    """Append the model section; return the shipped checkpoint and its measurement (None if skipped)."""
    from .dataset import load_dataset
    from .evaluate import evaluate_reconstruction
    from .models import VAE, ReconModel, load_checkpoint
    from .pipeline import default_checkpoint

    lines += ["## Reconstruction model on `val`", ""]
    for path, size in ((data, 64), (hires, 256)):
        if not path.exists() and (corpus / "val").is_dir():  # build what is missing from the corpus
            from .dataset import build_dataset, collect_font_paths, save_dataset

            path.parent.mkdir(parents=True, exist_ok=True)
            save_dataset(build_dataset(collect_font_paths([corpus / "val"]), size=size)[0], path)
    if not data.exists():
        lines += [f"Skipped: {data} not found (build it with `glyph2vec dataset build ../shared/fonts/val "
                  f"-o {data}`).", ""]
        return None
    model, blob = load_checkpoint(default_checkpoint(), ReconModel)
    ds = load_dataset(data)
    hi = load_dataset(hires) if hires.exists() else None
    t = time.perf_counter()
    m = evaluate_reconstruction(model, ds, hi, glyphs, 0, with_potrace=hi is not None)
    dt = time.perf_counter() - t
    cmd = (f"glyph2vec evaluate recon --data {data}" + (f" --hires {hires} --potrace" if hi else "")
           + f" --glyphs {glyphs}")
    cost = blob.get("training_cost")
    lines += [f"Shipped checkpoint `glyph2vec/weights/recon.pt` (step {blob.get('step')}"
              + (f"; {training_cost_text(cost)}" if cost else "") + "). "
              f"Command: `{cmd}` ({dt:.0f} s). The same {m['glyphs']} glyphs (seeded sample of "
              f"{m['fonts']} fonts × A–Z) for every row.", "",
              "| output | SSIM | L1 [0,1] | L1 [0,255] |", "|---|---|---|---|"]
    field = {"exact": "sigmoid of the exact field", "distance": "sigmoid of the distance in pixels",
             "relaxed": "the paper's relaxed field"}[blob["config"]["field"]]
    for key, label in (("model_trained", f"training field ({field}) at pixel centres"),
                       ("model_exact", "exact field, supersampled 4×4 (what is exported)"),
                       ("vector", "exported vector outline re-rendered by FreeType")):
        s = m[key]
        lines.append(f"| {label} | {s['ssim']:.4f} | {s['l1']:.4f} | {s['l1_255']:.2f} |")
    lines += ["", f"- points per exported glyph (on + off curve): {m['points_per_glyph']:.1f}",
              f"- encode: {m['encode_s_per_glyph'] * 1000:.1f} ms/glyph; encode + contour + fit: "
              f"{m['vectorize_s_per_glyph']:.2f} s/glyph", ""]
    if hi is not None:
        lines += [f"IoU at {m['iou_size']}×{m['iou_size']} against the true outline rendered from the font:", "",
                  "| method | IoU | ms/glyph |", "|---|---|---|",
                  f"| glyph2vec vectors (from the 64×64 glyph) | {m['iou_vector']:.4f} | "
                  f"{m['vectorize_s_per_glyph'] * 1000:.0f} |"]
        if "iou_potrace" in m:
            lines += [f"| potrace (potracer) on the 64×64 glyph | {m['iou_potrace']:.4f} | "
                      f"{m['potrace_s_per_glyph'] * 1000:.0f} |",
                      f"| potrace after 4× bicubic upsampling | {m['iou_potrace_bicubic4x']:.4f} | "
                      f"{m['potrace_bicubic4x_s_per_glyph'] * 1000:.0f} |"]
        lines.append("")
    for vae in vaes:
        if not vae.exists():
            lines += [f"VAE baseline `{vae}`: not found, skipped.", ""]
            continue
        from .evaluate import evaluate_vae

        v, vblob = load_checkpoint(vae, VAE)
        r = evaluate_vae(v, ds, glyphs)
        h = vblob["history"][-1] if vblob.get("history") else {}
        wall = h.get("wall_total_s", h.get("wall_s", 0))
        cost = f"{wall / 60:.0f} min wall" + (f", {h['cpu_total_s'] / 3600:.2f} CPU-hours" if "cpu_total_s" in h else "")
        threads = vblob.get("train_config", {}).get("threads") or "default"
        init = vblob.get("train_config", {}).get("init")
        origin = f"fine-tuned from `{init}` (cost included), " if init else ""
        vcost = f"{cost}, {threads} thread(s)" + (f"; the shipped model: {training_cost_text(blob['training_cost'])}"
                                                  if blob.get("training_cost") else "")
        lines += [f"VAE baseline `{vae}` (β = {vblob['config']['beta']}, step {vblob.get('step')}, {origin}"
                  f"{vcost}; `glyph2vec evaluate recon --data {data} "
                  f"--vae {vae}`), same glyphs: SSIM {r['ssim']:.4f}, L1 {r['l1']:.4f} ({r['l1_255']:.2f} on 0–255).",
                  ""]
    if refine_steps:
        n = min(glyphs, 104)
        iou_col = hi is not None
        lines += [f"Test-time refinement (`--refine N`), {n} glyphs, batched 64 at a time"
                  f" (`glyph2vec evaluate recon --data {data} --glyphs {n} --refine N`):", "",
                  "| N | exact-field SSIM | vector SSIM |" + (f" vector IoU at {hi.size} |" if iou_col else "")
                  + " s/glyph of refinement |", "|---|---|---|" + ("---|" if iou_col else "") + "---|"]
        base = evaluate_reconstruction(model, ds, hi, n, 0, with_potrace=iou_col)
        lines.append(f"| 0 | {base['model_exact']['ssim']:.4f} | {base['vector']['ssim']:.4f} |"
                     + (f" {base['iou_vector']:.4f} |" if iou_col else "") + " 0 |")
        for k in refine_steps:
            r = evaluate_reconstruction(model, ds, hi, n, k)
            lines.append(f"| {k} | {r['refined_exact']['ssim']:.4f} | {r['refined_vector']['ssim']:.4f} |"
                         + (f" {r['iou_refined_vector']:.4f} |" if iou_col else "")
                         + f" {r['refine_s_per_glyph']:.3f} |")
        lines.append("")
        if "iou_potrace" in base:
            lines += [f"On these {n} glyphs potrace scores IoU {base['iou_potrace']:.4f} "
                      f"({base['iou_potrace_bicubic4x']:.4f} after 4× bicubic upsampling).", ""]
    return blob, m


def write_model_card(path: Path, blob: dict, metrics: dict | None, notes: str = "") -> None:
    """The shipped checkpoint's card, from the checkpoint's own record and the bench's measurement."""
    cfg, tcfg, hist = blob["config"], blob.get("train_config", {}), blob.get("history", [])
    lines = ["# Model card: `recon.pt`", "",
             "Reconstruction model of glyph2vec: a 64×64 glyph image → 16 primitives × 6 quadratic curves.",
             "Regenerated by `make bench` from the checkpoint's stored record; training notes below are "
             "from the run logs.", "",
             "## Data", "",
             "- stages 1–3 trained on `../shared/fonts/train` (2349 faces, A–Z, 64×64, `glyph2vec dataset build "
             "../shared/fonts/train -o data/train.npz`); stage 4 on its 2330 faces with all of A–Z a–z 0–9 "
             "(`--chars alnum -o data/train62.npz`)",
             "- checkpoint selected on `../shared/fonts/val` (205 faces with all 62 characters; a fixed sample of "
             f"{tcfg.get('val_glyphs', '?')} glyphs) by the exact-field SSIM", "",
             "## Model and training", "",
             f"- config: `{json.dumps(cfg)}`",
             f"- training: `{json.dumps({k: v for k, v in tcfg.items()})}`",
             *([f"- fine-tuned from `{tcfg['init']}` (the earlier stages are in the training notes below)"]
               if tcfg.get("init") else []),
             *([f"- loss targets: the training fonts rendered at {tcfg['target_size']}×{tcfg['target_size']} "
                f"(the input stays {cfg['canvas']}×{cfg['canvas']})"] if tcfg.get("target_size") else []),
             *([f"- cost: {training_cost_text(blob['training_cost'])} "
                f"({blob['training_cost'].get('source', 'from the run logs')})"] if blob.get("training_cost") else []),
             f"- step of this checkpoint: {blob.get('step')}; format version {blob.get('format_version')}, "
             f"glyph2vec {blob.get('glyph2vec_version')}; weights stored as fp16", "",
             "Validation during this checkpoint's run (fixed val sample; SSIM of the training field and of the "
             "exact field):", "",
             "| step | SSIM trained field | SSIM exact field | L1 exact | primitives in use |", "|---|---|---|---|---|"]
    for h in hist:
        lines.append(f"| {h['step']} | {h['ssim_trained']:.4f} | {h['ssim_exact']:.4f} | {h['l1_exact']:.4f} | "
                     f"{h.get('primitives_used', 'not logged')} |")
    if metrics:
        lines += ["", "## Measured on val by `make bench`", "",
                  f"- exact field SSIM {metrics['model_exact']['ssim']:.4f}, exported vectors SSIM "
                  f"{metrics['vector']['ssim']:.4f} ({metrics['glyphs']} glyphs); see BENCHMARKS.md"]
    if notes:
        lines += ["", notes.rstrip()]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


#: Each part of the bench and the headings of the sections it writes (what ``--skip`` keeps).
PARTS = {
    "backend": ("## Back end",),
    "dataset": ("## Dataset build",),
    "model": ("## Reconstruction model",),
    "outlines": ("## Outline quality", "## vectorize per character subset"),
    "fonts": ("## Written fonts", "## Kerning"),
    "inputs": ("## Inputs made the way users make them",),
    "transfer": ("## One-shot style transfer",),
    "generated": ("## Generated outlines",),
    "ufo": ("## UFO sources",),
    "fontbakery": ("## fontbakery",),
    "fuzz": ("## Fuzzing",),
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
    """A skipped part's sections as the previous run wrote them, marked as kept."""
    for prefix in PARTS[part]:
        for head, body in previous.items():
            if head.startswith(prefix):
                lines += [head, "", f"*(Kept from the previous `make bench`: this run skipped `{part}`.)*", "",
                          body.replace("*(Kept from the previous `make bench`: this run skipped "
                                       f"`{part}`.)*\n\n", ""), ""]


def bench_fuzz(lines: list[str], examples: int = 10_000) -> None:
    """The fuzz tests at length (CI runs a few examples of each)."""
    t = time.time()
    env = dict(os.environ, FUZZ_EXAMPLES=str(examples))
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_fuzz.py"],
                       capture_output=True, text=True, env=env)
    tail = (r.stdout.strip().splitlines() or ["(no output)"])[-1]
    lines += ["## Fuzzing", "",
              f"`FUZZ_EXAMPLES={examples} python -m pytest tests/test_fuzz.py`: {examples:,} random and mutated image "
              f"files through `read_image` + `measure`, and {examples:,} mutated curves files through `load_curves` "
              f"({time.time() - t:.0f} s): **{'no exception other than the user error types, no hang' if r.returncode == 0 else 'FAILED'}** "
              f"(pytest: `{tail}`). Found and fixed while building the normaliser: a flat all-black image was taken "
              "for light-on-dark and reported as blank; it is now \"all ink\". CI runs 60 examples of each.", ""]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("BENCHMARKS.md"))
    ap.add_argument("--corpus", type=Path, default=Path("../shared/fonts"))
    ap.add_argument("--data", type=Path, default=Path("data/val.npz"))
    ap.add_argument("--hires", type=Path, default=Path("data/val256.npz"))
    ap.add_argument("--glyphs", type=int, default=260)
    ap.add_argument("--refine", type=int, nargs="*", default=[10, 20, 50, 100])
    ap.add_argument("--vae", type=Path, nargs="*",
                    default=[Path("benchmarks/vae-beta1.pt"), Path("benchmarks/vae-beta0.001.pt")])
    ap.add_argument("--card", type=Path, default=Path("glyph2vec/weights/MODEL_CARD.md"))
    ap.add_argument("--skip", nargs="*", default=[], choices=list(PARTS),
                    help="parts not measured this run: their sections are kept from the previous --out, marked so")
    ap.add_argument("--transfer", type=Path, default=Path("glyph2vec/weights/transfer.pt"))
    a = ap.parse_args(argv)
    import torch

    previous = previous_sections(a.out)
    lines = ["# Benchmarks", "",
             f"Written by `make bench` (`python -m glyph2vec.bench`), glyph2vec {__version__}, "
             f"{time.strftime('%Y-%m-%d')}, on {platform.machine()} with {os.cpu_count()} cores, "
             f"torch {torch.__version__} ({torch.get_num_threads()} threads), no GPU."
             + (f" Skipped this run (sections kept from the previous one): {', '.join(a.skip)}." if a.skip else ""), ""]
    from . import bench_more
    from .models import ReconModel, load_checkpoint
    from .pipeline import default_checkpoint

    recon = load_checkpoint(default_checkpoint(), ReconModel)[0]

    def model_part():
        measured = bench_model(lines, a.data, a.hires, a.glyphs, a.refine, a.vae, a.corpus)
        if measured is not None:
            notes = Path("glyph2vec/weights/TRAINING_NOTES.md")
            write_model_card(a.card, *measured, notes.read_text(encoding="utf-8") if notes.exists() else "")

    def transfer_part():
        bench_more.bench_transfer(lines, a.transfer, default_checkpoint())
        if a.transfer.exists():
            bench_more.write_transfer_card(Path("glyph2vec/weights/TRANSFER_MODEL_CARD.md"), a.transfer)

    runs = {
        "backend": lambda: bench_backend(lines),
        "dataset": lambda: bench_dataset(lines, a.corpus),
        "model": model_part,
        "outlines": lambda: (bench_more.bench_outlines(lines, recon, a.data, a.hires),
                             bench_more.bench_subsets(lines, recon)),
        "fonts": lambda: (bench_more.bench_fonts(lines, recon, a.transfer, a.data, a.corpus),
                          bench_more.bench_kerning(lines, recon)),
        "inputs": lambda: bench_more.bench_inputs(lines, recon, a.transfer),
        "transfer": transfer_part,
        "generated": lambda: bench_more.bench_generated(lines, recon, a.transfer),
        "ufo": lambda: bench_more.bench_ufo(lines, a.transfer),
        "fontbakery": lambda: bench_more.bench_fontbakery(lines, a.transfer),
        "fuzz": lambda: bench_fuzz(lines),
    }
    for part, run in runs.items():
        t = time.time()
        if part in a.skip:
            keep_previous(lines, previous, part)
            continue
        run()
        print(f"{part}: {time.time() - t:.0f} s", flush=True)
    a.out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
