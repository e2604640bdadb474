"""Inputs made the way users make them (scans, margins, sizes, placements)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


#: Degradations of a glyph drawn at 512×512 in the dataset's placement (gray uint8, 255 = paper),
#: the way users make references; each returns the image a user would hand over.
def _scan(a: np.ndarray) -> np.ndarray:
    """A photo-like scan: blurred, grey paper and ink, uneven light, JPEG at quality 40."""
    import io

    from PIL import Image, ImageFilter

    im = Image.fromarray(np.uint8(40 + a.astype(np.float32) * (235 - 40) / 255)).filter(ImageFilter.GaussianBlur(2.5))
    shade = np.linspace(0.8, 1.0, a.shape[1])[None, :]
    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.asarray(im) * shade)).save(buf, format="JPEG", quality=40)
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("L"))


def _huge_margin(a: np.ndarray) -> np.ndarray:
    out = np.full((4 * a.shape[0], 4 * a.shape[1]), 255, np.uint8)
    out[700:700 + a.shape[0], 1100:1100 + a.shape[1]] = a
    return out


def _tiny(a: np.ndarray) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.fromarray(a).resize((32, 32), Image.LANCZOS))


def _em_placement_64(a: np.ndarray) -> np.ndarray:
    """The glyph drawn 64×64 in another placement: 1 em = the canvas (cap height 0.7 em), baseline at row 52."""
    from PIL import Image

    from glyph2vec.shapes.convention import DEFAULT

    S = a.shape[0]
    k = (0.7 * S) / (DEFAULT.cap_height * S / 2)  # the em placement's cap height over the convention's
    base = (DEFAULT.baseline_y + 1) / 2 * S  # the convention's baseline row
    # output pixel (u, v) <- input (S/2 + (u - S/2) / k, base + (v - 52/64 S) / k)
    im = Image.fromarray(a).transform((S, S), Image.AFFINE,
                                      (1 / k, 0, S / 2 - S / 2 / k, 0, 1 / k, base - 52 / 64 * S / k),
                                      resample=Image.BILINEAR, fillcolor=255)
    return np.asarray(im.resize((64, 64), Image.LANCZOS))


DEGRADATIONS = {
    "drawn at 512×512": lambda a: a,
    "photo-like scan (blur, grey paper, uneven light, JPEG q40)": _scan,
    "white on black": lambda a: 255 - a,
    "huge margin (2048×2048, glyph off centre)": _huge_margin,
    "tiny (32×32 image, cap height 18 px)": _tiny,
    "64×64 in another placement (1 em = canvas, baseline row 52)": _em_placement_64,
}


def bench_inputs(lines: list[str], recon, transfer_ckpt: Path, n_fonts: int = 12, refine: int = 0) -> None:
    """How much vectorize's IoU and style-transfer's one-shot SSIM drop when the inputs are made
    the way users make them (degraded), against the dataset's clean 64×64 images."""
    import torch

    from glyph2vec.shapes import implicit
    from glyph2vec.images import normalize
    from glyph2vec.learning.dataset import GlyphDataset, load_dataset
    from glyph2vec.learning.evaluate import TRANSFER_SEED
    from benchmarks.measures import outline_quality
    from glyph2vec.learning.metrics import row_scores
    from glyph2vec.images.follow import FollowSettings
    from glyph2vec.fonts.read import open_font_path, render_font
    from glyph2vec.models.inference import TRANSFER_KINDS
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import transfer_params

    val, hires, val62 = Path("data/val.npz"), Path("data/val256.npz"), Path("data/val62.npz")
    lines += ["## Inputs made the way users make them", ""]
    if not (val.exists() and hires.exists() and val62.exists()):
        lines += ["Skipped: data/val.npz, data/val256.npz or data/val62.npz not found.", ""]
        return
    ds, hi, ds62 = load_dataset(val), load_dataset(hires), load_dataset(val62)
    rng = np.random.default_rng(TRANSFER_SEED)
    order = rng.permutation(len(ds))
    picked, renders = [], []
    for i in order:
        g = render_font(open_font_path(ds.paths[i]), ds.chars, 512)
        if g.fit_scale < 1.0:  # shrunk to fit: its 64×64 images are not at the convention's cap height
            continue
        picked.append(int(i))
        renders.append(g.images)
        if len(picked) == n_fonts:
            break
    sub = lambda d: GlyphDataset(np.ascontiguousarray(d.images[picked]), tuple(d.paths[i] for i in picked),  # noqa: E731
                                 d.chars, d.size)
    clean, truth_hi = sub(ds), sub(hi)
    n = len(picked) * len(ds.chars)
    variants, fines = {"clean: the dataset's 64×64 images": clean}, {}
    for name, fn in DEGRADATIONS.items():
        imgs, fine = np.zeros_like(clean.images), []
        for f, r in enumerate(renders):
            norm = normalize.normalise_fine([(fn(r[c]).astype(np.float32) / 255.0, ch, f"{ch}.png")
                                             for c, ch in enumerate(ds.chars)], most_detail=FollowSettings.most_detail)
            for x in norm:
                if isinstance(x, normalize.InputError):
                    raise x
            imgs[f] = np.uint8(np.clip(np.stack([x[0] for x in norm]), 0, 1) * 255 + 0.5)
            fine += [None if x[1] is None else np.clip(x[1], 0, 1) for x in norm]
        variants[name] = GlyphDataset(imgs, clean.paths, clean.chars, clean.size)
        fines[name] = fine
    model = load_checkpoint(transfer_ckpt, TRANSFER_KINDS)[0] if transfer_ckpt.exists() else None
    lines += [f"{len(picked)} val fonts (seeded, not shrunk to fit), 26 capitals each, drawn at 512×512 from the font "
              "files and degraded as below, then read through `glyph2vec.images.normalize` with their letters known (one "
              f"scale per font). vectorize as it writes ({refine} refinement steps; the outline follows the drawing at its own "
              "resolution where it has more pixels than the canvas, up to 8× finer: `normalize.normalise_fine`); beside it "
              "the outline following the 64×64 canvas alone (vectorize before it followed drawings at their resolution), "
              "against the true outline at "
              "256 (`evaluate.outline_quality`). style-transfer (the shipped transfer model, no refinement): one seeded "
              "capital of the font, degraded the same way, is the only reference; 64×64 exact-field SSIM over A–Z against the true glyphs.",
              "", "| input | vectorize IoU at 256 (p5) | the 64×64 canvas alone (p5) | one-shot SSIM A–Z | L1 (0–255) |",
              "|---|---|---|---|---|"]
    upper = ds.chars
    ref_rng = np.random.default_rng(TRANSFER_SEED + 1)
    ref_letters = [upper[i] for i in ref_rng.integers(0, len(upper), size=len(picked))]
    truth62 = ds62.images.astype(np.float32) / 255.0
    names62 = list(ds62.paths)
    for name, v in variants.items():
        q = outline_quality(recon, v, truth_hi, n_glyphs=n, refine_steps=refine, with_potrace=False,
                            follow=FollowSettings())["glyph2vec"]
        qf = outline_quality(recon, v, truth_hi, n_glyphs=n, refine_steps=refine, with_potrace=False,
                             follow=FollowSettings(), fine=fines[name])["glyph2vec"] if name in fines else q
        cell = "—", "—"
        if model is not None:
            preds, truths = [], []
            for f, letter in enumerate(ref_letters):
                if v.paths[f] not in names62:
                    continue
                ref = v.images[f, upper.index(letter)].astype(np.float32) / 255.0
                P = transfer_params(model, ref[None], [letter], ds62.chars, 0)  # the letters the truth holds
                preds.append(implicit.exact_raster(torch.from_numpy(np.stack([P[c] for c in ds62.chars])),
                                                   64).numpy())
                truths.append(truth62[names62.index(v.paths[f])])
            if preds:
                s = row_scores(np.stack(preds), np.stack(truths), ds62.chars, upper)["upper"]
                cell = f"{s['ssim']:.4f}", f"{s['l1_255']:.2f}"
        lines.append(f"| {name} | {qf['iou_mean']:.4f} ({qf['iou_p5']:.3f}) | {q['iou_mean']:.4f} ({q['iou_p5']:.3f}) | "
                     f"{cell[0]} | {cell[1]} |")
    lines.append("")
