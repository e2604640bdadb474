"""A family from one reference (`style-transfer --weights`): val families with a regular and a bold (and a
light), the bold (light) made from one seeded capital of the regular, beside offset rows and the oracle."""

from __future__ import annotations

import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.drawings import save_stacked

FAMILY_SEED = 4242
#: Stems are read on these letters' left stems, between these shares of the cap height over the baseline.
STEM_LETTERS, STEM_ROWS = "HILNinlmh", (0.2, 0.6)


def stem_width(img: np.ndarray, chars: str, letters: str = STEM_LETTERS) -> float | None:
    """The median left-stem width (canvas px, sub-pixel: the ink coverage summed over the run) of a font's
    64x64 glyphs (C, S, S), paper 1."""
    from glyph2vec.shapes.convention import DEFAULT

    c = DEFAULT
    px = c.canvas / 2
    base = (c.baseline_y + 1) * px
    cap = c.cap_height * px
    rows = range(int(base - STEM_ROWS[1] * cap), int(base - STEM_ROWS[0] * cap))
    widths = []
    for ch in letters:
        if ch not in chars:
            continue
        cov = 1.0 - img[chars.index(ch)]
        for r in rows:
            line = cov[r]
            on = np.nonzero(line > 0.5)[0]
            if not len(on):
                continue
            a = b = on[0]
            while a > 0 and line[a - 1] > 0.05:
                a -= 1
            while b + 1 < len(line) and line[b + 1] > 0.05:
                b += 1
            widths.append(float(line[a:b + 1].sum()))
    return float(np.median(widths)) if widths else None


def offset(img: np.ndarray, px: float) -> np.ndarray:
    """Glyph images (N, S, S) made bolder (``px`` > 0) or lighter by ``px`` on every edge: what a font
    editor's "Change Weight" does (a uniform offset of the outline), anti-aliased."""
    from scipy.ndimage import distance_transform_edt

    out = np.empty_like(img)
    for k, g in enumerate(img):
        ink = g < 0.5
        signed = distance_transform_edt(~ink) - distance_transform_edt(ink)  # > 0 outside the ink
        out[k] = 1.0 - np.clip(0.5 - (signed - px), 0.0, 1.0)
    return out.astype(np.float32)


def holes(img: np.ndarray) -> np.ndarray:
    """Counters of each glyph image (N, S, S): paper components that do not touch the border."""
    from scipy.ndimage import label

    out = []
    for g in img:
        lab, n = label(g >= 0.5)
        edge = set(np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))) - {0}
        out.append(n - len(edge))
    return np.array(out)


def _manifest(corpus: Path) -> dict:
    with open(corpus / "manifest.tsv", newline="", encoding="utf-8") as f:
        return {r["file"]: r for r in csv.DictReader(f, delimiter="\t")}


def _pairs(paths, manifest: dict, source: int, target: int) -> list[tuple[int, int]]:
    """(dataset index of the ``source`` weight, of the ``target`` weight) of each upright val family with both."""
    by = {}
    for i, p in enumerate(paths):
        r = manifest.get(Path(str(p).split("#")[0]).name)
        if r and r["italic"] == "0":
            by.setdefault(r["family_key"], {})[int(r["weight"])] = i
    return [(w[source], w[target]) for _, w in sorted(by.items()) if source in w and target in w]


def bench_family(lines: list[str], corpus: Path = Path("../shared/fonts")) -> None:
    import torch

    from glyph2vec.jobs.transfer import transfer_model
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.learning.metrics import ssim_batch
    from glyph2vec.models.family import BankFamilies
    from glyph2vec.models.inference import bank_fonts, family_params, transfer_params
    from glyph2vec.shapes.implicit import exact_raster

    lines += ["## Families", ""]
    val62 = Path("data/val62.npz")
    if not val62.exists() or not (corpus / "manifest.tsv").exists():
        lines += ["Skipped: data/val62.npz or the corpus manifest not found.", ""]
        return
    ds = load_dataset(val62)
    chars = ds.chars
    caps = [i for i, c in enumerate(chars) if c.isupper()]
    manifest = _manifest(corpus)
    model = transfer_model()
    rows = bank_fonts()
    fams = BankFamilies.from_rows(rows)
    rng = np.random.default_rng(FAMILY_SEED)

    def raster(params: dict) -> np.ndarray:
        return exact_raster(torch.from_numpy(np.stack([params[c] for c in chars])), 64).numpy()

    held = [model.cfg.chars.index(c) for c in chars]  # the bank's codes of the letters the truth holds
    with torch.no_grad():
        bank = model.bank()[:, held]  # dequantised once, not twice a pair
    table, chosen = [], []
    for source, target in ((400, 700), (400, 300)):
        pairs = _pairs(ds.paths, manifest, source, target)
        acc = {k: {"ssim": [], "l1": [], "ratio": [], "topo": []} for k in
               ("learned", "analogy", "regular", "offset", "true offset", "oracle")}
        own_w, oracle_n = [], 0
        for reg, tgt in pairs:
            ref = str(rng.choice(list(model.cfg.ref_chars)))
            if target == 700:
                chosen.append((reg, tgt, ref))
            refs = ds.images[reg, chars.index(ref)][None].astype(np.float32) / 255.0
            true_reg = ds.images[reg].astype(np.float32) / 255.0
            true_tgt = ds.images[tgt].astype(np.float32) / 255.0
            own, by = family_params(model, refs, [ref], chars, [target], rows)
            own_w.append(own)
            gen = raster(by[target])
            analogy = raster(family_params(model, refs, [ref], chars, [target], rows, learned=False)[1][target])
            regular = raster(transfer_params(model, refs, [ref], chars, 0, 20))
            s_reg, s_tgt = stem_width(true_reg, chars), stem_width(true_tgt, chars)
            d = (s_tgt - s_reg) / 2.0 if s_reg and s_tgt else 0.0
            rows_ = {"learned": gen, "analogy": analogy, "regular": regular, "offset": offset(regular, d), "true offset": offset(true_reg, d)}
            # the oracle: the bank font nearest the true regular (all its letters' codes), its family's target weight
            with torch.no_grad():
                z = model.encode(torch.from_numpy(true_reg)[:, None])
            near = int(((bank - z[None]) ** 2).sum(-1).sum(-1).argmin())
            sib = fams.member(near, target)
            if sib is not None:
                oracle_n += 1
                with torch.no_grad():
                    rows_["oracle"] = exact_raster(model.recon.decode(bank[sib]), 64).numpy()
            true_ratio = s_tgt / s_reg if s_reg and s_tgt else None
            true_holes = holes(true_tgt)
            gen_reg_stem = stem_width(regular, chars)
            for k, img in rows_.items():
                a = acc[k]
                a["ssim"].append(float(ssim_batch(img[caps], true_tgt[caps]).mean()))
                a["l1"].append(float(np.abs(img[caps] - true_tgt[caps]).mean()))
                base_stem = s_reg if k in ("true offset", "oracle") else gen_reg_stem
                s = stem_width(img, chars)
                if true_ratio and s and base_stem:
                    a["ratio"].append(abs((s / base_stem) / true_ratio - 1.0))
                a["topo"].append(float((holes(img) == true_holes).mean()))
        table.append((source, target, len(pairs), acc, own_w, oracle_n))
    lines += ["`python -m benchmarks.run --only family`: every upright val family with both weights (the manifest's "
              f"`family_key`; seeded, seed {FAMILY_SEED}): one capital of its regular (a 64×64 glyph of "
              "`data/val62.npz`) in, the other weight made as `style-transfer REF --weights` makes it "
              "(`inference.family_params`: the reference's weight read from its nearest training fonts; the target "
              "weight by the learned correction `weights/weight_shift.pt`, an MLP trained on the bank's codes of every "
              "pair of one training family's weights (`tools/train_weight_shift.py`, 61 s on 2 cores), or by the "
              "analogy, the nearest 8 training families' move between the two weights; either added to each letter's "
              "code). "
              "Scored against the true font of the target weight at 64×64 (the model's raster), capitals A–Z: SSIM "
              "and L1; **stem ratio off**: |(target stem / regular stem) ÷ the true fonts' ratio − 1| (stems: the "
              f"median left-stem width of {STEM_LETTERS} between {STEM_ROWS[0]:.0%} and {STEM_ROWS[1]:.0%} of the cap "
              "height, sub-pixel), its regular being the generated regular for generated rows and the true regular "
              "for the others; **counters as the true font's**: the share of glyphs with as many counters as the "
              "true target font's. Peers: the generated regular unchanged; it offset uniformly by half the true "
              "fonts' stem difference on every edge (\"Change Weight\" with the weight known); the true regular "
              "offset the same; the oracle (the training font nearest the true regular, all 62 letters' codes) "
              "family's own font of the target weight, decoded from its bank codes, where it has one.", "",
              "| weights | families | row | SSIM A–Z | L1 A–Z | stem ratio off (median) | within 10% | counters as the "
              "true font's |", "|---|---|---|---|---|---|---|---|"]
    for source, target, n, acc, own_w, oracle_n in table:
        for k, a in acc.items():
            if not a["ssim"]:
                continue
            label = {"learned": "**learned correction (ours, shipped)**", "analogy": "analogy (ours, the first lead)",
                     "regular": "generated regular, unchanged",
                     "offset": "generated regular, offset", "true offset": "true regular, offset",
                     "oracle": f"oracle's sibling ({oracle_n} of {n} have one)"}[k]
            r = np.asarray(a["ratio"])
            lines.append(f"| {source} → {target} | {n} | {label} | {np.mean(a['ssim']):.4f} | {np.mean(a['l1']):.4f} | "
                         f"{np.median(r):.3f} | {(r <= 0.1).mean():.0%} | {np.mean(a['topo']):.1%} |")
        lines.append(f"| {source} → {target} | | weight read for the reference | median {int(np.median(own_w))}, "
                     f"{np.mean(np.asarray(own_w) == source):.0%} exactly {source} | | | | |")
    lines += ["", "Speed: the whole runs under \"Variable font\" below (one font, three static weights, the variable font, "
              "each the median of three, beside `import torch`).", ""]
    family_sheet(ds, chosen[:SHEET_FAMILIES])
    lines += [f"Contact sheet: `{FAMILY_SHEET}`, the first {SHEET_FAMILIES} of the 400 → 700 families (their bench "
              f"references): \"{SHEET_TEXT}\" at {SHEET_PX} px set by FreeType, each family's true regular, true bold "
              "and the bold `style-transfer REF --weights 700` writes, left to right.", ""]
    bench_variable(lines)


#: The contact sheet of the families: how many, the text and its size.
SHEET_FAMILIES, SHEET_TEXT, SHEET_PX = 6, "Hamb04", 200
FAMILY_SHEET = Path("benchmarks/family-200px.png")


def family_sheet(ds, chosen: list) -> None:
    """``chosen``: [(regular's index in ``ds``, bold's, the reference capital)] -> FAMILY_SHEET: a row a
    family, its true regular, true bold and the bold written from the capital, set at SHEET_PX."""
    from fontTools.ttLib import TTFont
    from PIL import Image

    rows = []
    with tempfile.TemporaryDirectory() as d:
        for reg, tgt, ref in chosen:
            png = Path(d) / f"{reg}_{ref}.png"
            Image.fromarray(ds.images[reg, ds.chars.index(ref)]).save(png)
            out = Path(d) / f"fam{reg}"
            subprocess.run([sys.executable, "-m", "glyph2vec", "style-transfer", str(png), "-o", str(out), "--weights",
                            "700"], check=True, capture_output=True)
            made = next(out.glob("*.ttf"))
            cells = [set_line(TTFont(str(ds.paths[k])), SHEET_TEXT, SHEET_PX) for k in (reg, tgt)]
            cells.append(set_line(TTFont(str(made)), SHEET_TEXT, SHEET_PX))
            h = max(c.shape[0] for c in cells)
            rows.append(Image.fromarray(np.hstack([np.pad(c, ((0, h - c.shape[0]), (0, SHEET_PX // 4)),
                                                          constant_values=255) for c in cells])))
    save_stacked(rows, FAMILY_SHEET, gap=0)


#: The variable font's part: its weights, the instances compared with the static fonts, and the specimen.
VARIABLE_WEIGHTS = "300,400,700"
AXIS_STEPS = 7
AXIS_TEXT = "Hamburg Rag 0123"
AXIS_SPECIMEN = Path("benchmarks/family-axis-100px.png")


def set_line(font, text: str, px: int) -> np.ndarray:
    """A line of text set in a TTFont (an instance) by FreeType through fontTools' FreeTypePen, glyph by
    glyph at their advances (no shaping): gray (H, W) uint8, paper 255."""
    from fontTools.pens.freetypePen import FreeTypePen

    gs, cmap = font.getGlyphSet(), font.getBestCmap()
    upm = font["head"].unitsPerEm
    pen, x = FreeTypePen(gs), 0.0
    from fontTools.pens.transformPen import TransformPen

    for ch in text:
        name = cmap.get(ord(ch))
        if name is None:
            continue
        gs[name].draw(TransformPen(pen, (1, 0, 0, 1, x, 0)))
        x += gs[name].width
    k = px / upm
    w, h = int(x * k) + px // 2, int(1.3 * px)
    a = pen.array(width=w, height=h, transform=(k, 0, 0, k, px // 4, 0.3 * px))
    return (255 - np.clip(a, 0, 1) * 255).astype(np.uint8)


def hb_coverage(path, chars: str, size: int, window: tuple, location: dict | None = None) -> np.ndarray:
    """Each character shaped by HarfBuzz in a font file (at a variation ``location``: the instance
    HarfBuzz itself interpolates), its glyph drawn by HarfBuzz and rasterised by FreeType on ``window``
    (font units): coverage (N, size, size), 1 = ink."""
    import uharfbuzz as hb
    from fontTools.pens.freetypePen import FreeTypePen

    font = hb.Font(hb.Face(hb.Blob(Path(path).read_bytes())))
    if location:
        font.set_variations(location)
    x0, y0, x1, y1 = window
    sx, sy = size / (x1 - x0), size / (y1 - y0)
    out = []
    for c in chars:
        buf = hb.Buffer()
        buf.add_str(c)
        buf.guess_segment_properties()
        hb.shape(font, buf)
        pen = FreeTypePen(None)
        font.draw_glyph_with_pen(buf.glyph_infos[0].codepoint, pen)
        out.append(pen.array(width=size, height=size, transform=(sx, 0, 0, sy, -x0 * sx, -y0 * sy)))
    return np.stack(out)


#: Whole runs timed on the README reference, of which the median is given (this machine's times vary).
SPEED_RUNS = 3
#: Val references (one seeded capital each) the variable font is checked on beside the README's.
VARIABLE_REFERENCES, VARIABLE_SEED = 6, 77


def _variable_references(folder: Path) -> list[tuple[str, str]]:
    """[(png path, what it is)]: the README's reference, then VARIABLE_REFERENCES seeded val fonts' capitals
    (64×64, as data/val62.npz holds them), written into ``folder``."""
    from PIL import Image

    refs = [("examples/reference/R.png", "README reference (R)")]
    val62 = Path("data/val62.npz")
    if not val62.exists():
        return refs
    from glyph2vec.learning.dataset import load_dataset

    ds = load_dataset(val62)
    rng = np.random.default_rng(VARIABLE_SEED)
    caps = [c for c in ds.chars if c.isupper()]
    for i in rng.choice(len(ds.paths), VARIABLE_REFERENCES, replace=False):
        c = str(rng.choice(caps))
        path = folder / f"ref{i}_{c}.png"
        Image.fromarray(ds.images[i, ds.chars.index(c)]).save(path)
        refs.append((str(path), f"{Path(ds.paths[i]).name} ({c})"))
    return refs


def bench_variable(lines: list[str], exe: str | None = None) -> None:
    """`--weights ... --variable` on the README's reference and on seeded val references: interpolatable,
    OTS, fontbakery (the README's), the instances HarfBuzz shapes against the static fonts `--weights`
    writes, whole-run time, and the weight axis in AXIS_STEPS steps."""
    import os
    import re
    import shutil

    from fontTools.ttLib import TTFont
    from fontTools.varLib.instancer import instantiateVariableFont
    from PIL import Image

    from glyph2vec.learning.metrics import ssim_batch
    from glyph2vec.models.config import ALNUM

    weights = list(map(int, VARIABLE_WEIGHTS.split(",")))
    exe = exe or os.environ.get("FONTBAKERY") or shutil.which("fontbakery")
    window = (-100, -300, 1100, 900)

    def run(*cmd):
        t = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "glyph2vec", *cmd], capture_output=True, text=True)
        return time.perf_counter() - t, r

    table, all_ssim, problems_all = [], {w: [] for w in weights}, 0
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import torch"], check=True, capture_output=True)
        torch_s = time.perf_counter() - t
        one = float(np.median([run("style-transfer", "examples/reference/R.png", "-o", str(d / f"one{k}.ttf"))[0]
                               for k in range(SPEED_RUNS)]))
        for n, (ref, label) in enumerate(_variable_references(d)):
            static_s, rs = run("style-transfer", ref, "-o", str(d / f"static{n}"), "--weights", VARIABLE_WEIGHTS)
            var_s, rv = run("style-transfer", ref, "-o", str(d / f"var{n}"), "--weights", VARIABLE_WEIGHTS,
                            "--variable")
            if rs.returncode or rv.returncode:
                table.append(f"| {label} | not written: {(rv.stderr or rs.stderr).strip().splitlines()[-1][:100]} "
                             "| | | | |")
                continue
            own = re.search(r"reference's weight: (\d+)", rv.stdout + rv.stderr)
            vf_path = next((d / f"var{n}").glob("*-VF.ttf"))
            ds_path = next((d / f"var{n}").glob("*.designspace"))
            interp = subprocess.run([sys.executable, "-m", "fontTools.varLib.interpolatable", str(ds_path)],
                                    capture_output=True, text=True)
            problems = [l for l in interp.stdout.splitlines() if l.strip()]
            problems_all += len(problems)
            cells = []
            for w in weights:
                static_font = next(p for p in (d / f"static{n}").glob("*.ttf")
                                   if TTFont(str(p))["OS/2"].usWeightClass == w)
                a = 1 - hb_coverage(vf_path, ALNUM, 64, window, {"wght": w}).astype(np.float32)
                b = 1 - hb_coverage(static_font, ALNUM, 64, window).astype(np.float32)
                v = ssim_batch(a, b)
                all_ssim[w].append(v)
                cells.append(f"{v.mean():.4f} / {v.min():.3f} / {(v >= 0.99).mean():.0%}")
            table.append(f"| {label} | {own.group(1) if own else '?'} | " + " | ".join(cells) + f" | {len(problems)} |")
            if n == 0:  # the README's: validity, speed (the median of SPEED_RUNS runs), the axis specimen
                static_s = float(np.median([static_s] + [run(
                    "style-transfer", ref, "-o", str(d / f"static{n}-{k}"), "--weights", VARIABLE_WEIGHTS)[0]
                    for k in range(1, SPEED_RUNS)]))
                var_s = float(np.median([var_s] + [run(
                    "style-transfer", ref, "-o", str(d / f"var{n}-{k}"), "--weights", VARIABLE_WEIGHTS, "--variable")[0]
                    for k in range(1, SPEED_RUNS)]))
                readme = (static_s, var_s)
                import ots

                ots_ok = ots.sanitize(str(vf_path), str(d / "ots.ttf"), capture_output=True).returncode == 0
                fb = None
                if exe:
                    from benchmarks.fonts import fontbakery_counts

                    counts = fontbakery_counts(exe, vf_path)
                    fb = f"FAIL {counts.get('FAIL', 0)}, ERROR {counts.get('ERROR', 0)}, WARN {counts.get('WARN', 0)}"
                lo, hi = min(weights), max(weights)
                save_stacked([Image.fromarray(set_line(instantiateVariableFont(
                    TTFont(str(vf_path)), {"wght": lo + (hi - lo) * k / (AXIS_STEPS - 1)}), AXIS_TEXT, 100))
                    for k in range(AXIS_STEPS)], AXIS_SPECIMEN, gap=0)
    static_s, var_s = readme
    pooled = {w: np.concatenate(v) for w, v in all_ssim.items() if v}
    lines += ["### Variable font", "",
              f"`style-transfer REF -o DIR --weights {VARIABLE_WEIGHTS} --variable`: every weight fitted as its static "
              "font is, then the reference's weight's points fitted to each other weight's outline (least squares "
              "both ways, `outlines/masters.py`), UFO masters, a designspace and the variable TTF ufo2ft compiles. "
              f"References: the README's and {VARIABLE_REFERENCES} val fonts' capitals (seed {VARIABLE_SEED}, 64×64 "
              "from `data/val62.npz`).", "",
              f"- `fontTools.varLib.interpolatable` on the designspaces: {problems_all} problems reported; the README "
              f"reference's variable font: OTS {'passes' if ots_ok else 'FAILS'}; fontbakery check-universal: "
              f"{fb or 'not run (FONTBAKERY unset)'}.",
              "- Instances against the static fonts `--weights` writes: HarfBuzz (uharfbuzz "
              f"{__import__('uharfbuzz').__version__}) shapes each of the 62 characters in the variable font at the "
              "weight and draws its glyph (HarfBuzz's own interpolation); the static font's glyph is drawn the same "
              "way; both rendered by FreeType at 64×64, SSIM per glyph: mean / least / share ≥ 0.99.", "",
              "| reference | weight read | " + " | ".join(f"{w}" for w in weights) + " | interpolatable problems |",
              "|---|---|" + "---|" * len(weights) + "---|", *table,
              "| **all** | | " + " | ".join(f"**{v.mean():.4f}** / {v.min():.3f} / {(v >= 0.99).mean():.0%}"
                                           for v in pooled.values()) + f" | {problems_all} |", "",
              f"- Whole runs on the README reference (the median of {SPEED_RUNS}): one `style-transfer` {one:.1f} s; "
              f"three static weights "
              f"{static_s:.1f} s ({static_s / one:.2f}×, target ≤ 2×); the variable font {var_s:.1f} s "
              f"({var_s / one:.2f}×, target ≤ 3×); `python -c \"import torch\"` {torch_s:.1f} s in the same run "
              f"({one / torch_s:.1f}×, {static_s / torch_s:.1f}× and {var_s / torch_s:.1f}× it).",
              f"- The weight axis in {AXIS_STEPS} steps from {min(weights)} to {max(weights)}, each instance set at "
              f"100 px by FreeType (fontTools' instancer and FreeTypePen, no shaping): `{AXIS_SPECIMEN}`.", ""]
