"""Measurements of the reconstruction model (``glyph2vec evaluate recon``) and figures.

Scores on a fixed, seeded sample of glyphs of a dataset:

* ``model_trained``: the training field (sigmoid of the exact field, or the relaxed
  field) at the 64 x 64 pixel centres, as the network sees it in training;
* ``model_exact``: the exact field, supersampled -- what is exported;
* ``vector``: the exported, fitted outline re-rendered by FreeType through the
  dataset's mapping (so the loss of vectorisation shows);
* with ``refine``: the same after test-time refinement;
* with a high-resolution copy of the dataset: IoU at that size against the true
  outline, for our vectors and for potrace on the 64 x 64 glyph (and after 4x
  bicubic upsampling), with seconds per glyph for each.
"""

from __future__ import annotations

import functools
from pathlib import Path
import time

import numpy as np
import torch

from ..shapes import implicit
from ..shapes.convention import DEFAULT
from .dataset import GlyphDataset, same_glyphs
from ..fonts.outline import glyph_outline
from ..fonts.coverage import outline_coverage
from ..models.inference import refine as refine_params
from .baselines import potrace_cover, potrace_coverage, potrace_trace
from .metrics import (IOU_LEVEL, iou, row_scores, scores, turning, wiggle)
from ..errors import DataMismatchError

#: Seed of the glyph sample, so every method is scored on the same glyphs.
SAMPLE_SEED = 1234


def sample_glyphs(ds: GlyphDataset, n: int) -> np.ndarray:
    total = len(ds) * len(ds.chars)
    if total == 0:
        raise DataMismatchError("the dataset has no glyphs")
    return np.random.default_rng(SAMPLE_SEED).choice(total, size=min(n, total), replace=False)












def evaluate_reconstruction(model, ds: GlyphDataset, hires: GlyphDataset | None = None, n_glyphs: int = 520,
                            refine_steps: int = 0, with_potrace: bool = False) -> dict:
    if hires is not None and not same_glyphs(hires, ds):
        raise DataMismatchError("the high-resolution dataset must hold the same fonts and chars as --data")
    idx = sample_glyphs(ds, n_glyphs)
    flat = ds.images.reshape(-1, ds.size, ds.size)
    target = flat[idx].astype(np.float32) / 255.0  # (N, S, S)
    x = torch.from_numpy(target)[:, None]
    pts = implicit.pixel_centres(ds.size, ds.size)
    t0 = time.time()
    with torch.no_grad():
        P = torch.cat([model(x[i:i + 128]) for i in range(0, len(x), 128)])
        trained = torch.cat([model.occupancy(P[i:i + 128], pts) for i in range(0, len(P), 128)])
    encode_s = (time.time() - t0) / len(x)
    trained = trained.view(-1, ds.size, ds.size).numpy()
    exact = implicit.exact_raster(P, ds.size).numpy()
    out = {"glyphs": int(len(idx)), "fonts": len(ds), "model_trained": scores(trained, target),
           "model_exact": scores(exact, target), "encode_s_per_glyph": encode_s}
    t0 = time.time()
    outlines = [glyph_outline(P[i].numpy()) for i in range(len(P))]
    out["vectorize_s_per_glyph"] = (time.time() - t0) / len(P) + encode_s
    vec = np.stack([1.0 - outline_coverage(o, ds.size) for o in outlines])
    out["vector"] = scores(vec, target)
    out["points_per_glyph"] = float(np.mean([sum(len(a) for _, a in o.recording) for o in outlines]))
    if refine_steps:
        t0 = time.time()
        Pr = torch.cat([refine_params(model, P[i:i + 64], target[i:i + 64], refine_steps)
                        for i in range(0, len(P), 64)])
        out["refine_steps"] = refine_steps
        out["refine_s_per_glyph"] = (time.time() - t0) / len(P)
        out["refined_exact"] = scores(implicit.exact_raster(Pr, ds.size).numpy(), target)
        refined = [glyph_outline(Pr[i].numpy()) for i in range(len(Pr))]
        out["refined_vector"] = scores(np.stack([1.0 - outline_coverage(o, ds.size) for o in refined]), target)
    if hires is not None:
        size = hires.size
        truth = hires.images.reshape(-1, size, size)[idx] < 128

        def meaniou(outs):
            return float(np.mean([iou(outline_coverage(o, size) >= IOU_LEVEL, t) for o, t in zip(outs, truth)]))

        out["iou_size"] = size
        out["iou_vector"] = meaniou(outlines)
        if refine_steps:
            out["iou_refined_vector"] = meaniou(refined)
        if with_potrace:
            for name, up in (("potrace", 1), ("potrace_bicubic4x", 4)):
                t0 = time.time()
                covs = [potrace_coverage(g, size, up) for g in target]
                out[f"{name}_s_per_glyph"] = (time.time() - t0) / len(target)
                out[f"iou_{name}"] = float(np.mean([iou(c >= IOU_LEVEL, t) for c, t in zip(covs, truth)]))
    return out


@torch.no_grad()
def evaluate_vae(vae, ds: GlyphDataset, n_glyphs: int = 520) -> dict:
    """SSIM and L1 of the VAE baseline's reconstructions on the same glyph sample."""
    idx = sample_glyphs(ds, n_glyphs)
    target = ds.images.reshape(-1, ds.size, ds.size)[idx].astype(np.float32) / 255.0
    x = torch.from_numpy(target)[:, None]
    pred = torch.cat([vae(x[i:i + 128])[:, 0] for i in range(0, len(x), 128)]).numpy()
    return scores(pred, target)




# --------------------------------------------------------------------------- outline quality (the turning measure)











@functools.lru_cache(maxsize=64)
def _face(path: str):
    """(font, glyph set, cmap, cap height or None) of a font file (``path#index`` for collections),
    opened once however many of its glyphs are measured; the cap height is the top of its H."""
    from ..fonts.read import h_height, open_font_path

    font = open_font_path(path)
    return font, font.getGlyphSet(), font.getBestCmap(), h_height(font)


def true_outline(path: str, char: str):
    """(recording in font units, cap height) of a character of a font file (``path#index`` for collections)."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    font, gs, cmap, cap = _face(path)
    rec = DecomposingRecordingPen(gs)
    gs[cmap[ord(char)]].draw(rec)
    return rec.value, float(cap if cap else font["head"].unitsPerEm * 0.7)


#: Runs of the contour + fit timing in :func:`outline_quality` (the fastest is reported).
FIT_TIMING_RUNS = 3


def outline_quality(model, ds: GlyphDataset, hires: GlyphDataset, n_glyphs: int = 104, refine_steps: int = 20,
                    settings=None, with_potrace: bool = True, keep_outlines: bool = False, follow=None,
                    fine: list | None = None) -> dict:
    """Outline measures on a seeded glyph sample: IoU at the hires size against the true
    outline (mean, 5th percentile, worst font), turning against the true outline's (mean ratio - 1),
    sharp turns and points per glyph, and the contour + fit time; for potrace after 4x bicubic too.
    ``follow`` (FollowSettings): the outlines follow the images as vectorize's do (then also the
    follow time and the departure from the curves' own outline); ``fine``: per glyph of ``ds`` in
    its flat order, the image on a finer canvas to follow (``normalize.normalise_fine``) or None.
    SSIM and L1 at the data size of the curves' exact field and of the written outline."""
    from ..fonts.policy import OutlineSettings

    settings = settings or OutlineSettings()
    idx = sample_glyphs(ds, n_glyphs)
    flat = ds.images.reshape(-1, ds.size, ds.size)
    target = flat[idx].astype(np.float32) / 255.0
    x = torch.from_numpy(target)[:, None]
    with torch.no_grad():
        P = torch.cat([model(x[i:i + 64]) for i in range(0, len(x), 64)])
    if refine_steps:
        P = torch.cat([refine_params(model, P[i:i + 64], target[i:i + 64], refine_steps) for i in range(0, len(P), 64)])
    shapes, extra = [P[i].numpy() for i in range(len(P))], {}
    if follow is not None:
        from ..images.follow import departure, follow_fields

        t0 = time.perf_counter()
        shapes = follow_fields(P, target, follow, None if fine is None else [fine[i] for i in idx])
        extra = {"follow_s_per_glyph": (time.perf_counter() - t0) / len(P),
                 "departure": float(departure(shapes, P, follow.upsample).mean())}
    fit_s = []
    for _ in range(FIT_TIMING_RUNS):  # the best of a few runs: this machine's timings vary by 25%
        t0 = time.perf_counter()
        outlines = [glyph_outline(x, settings=settings) for x in shapes]
        fit_s.append((time.perf_counter() - t0) / len(P))
    fit_s = min(fit_s)
    written = np.stack([1.0 - outline_coverage(o, ds.size) for o in outlines])
    extra.update({"exact": scores(implicit.exact_raster(P, ds.size).numpy(), target),
                  "written": scores(written, target)})
    size = hires.size
    truth = hires.images.reshape(-1, size, size)[idx] < 128
    fonts = idx // len(ds.chars)
    chars = [ds.chars[i % len(ds.chars)] for i in idx]
    rows = {"glyph2vec": [], "potrace_bicubic4x": [], "true": []}
    for k, (o, t) in enumerate(zip(outlines, truth)):
        rec, cap = true_outline(ds.paths[fonts[k]], chars[k])
        rows["true"].append((1.0, *turning(rec, cap), sum(len(a) for op, a in rec if op != "closePath")))
        overlap = iou(outline_coverage(o, size) >= IOU_LEVEL, t)
        rows["glyph2vec"].append((overlap, *turning(o.recording, 700.0), sum(len(a) for op, a in o.recording)))
        if with_potrace:
            try:
                prec, side = potrace_trace(target[k], 4)
            except (ValueError, ZeroDivisionError):  # potracer's optimiser fails on a few bitmaps
                continue
            cov = potrace_cover(prec, side, size) >= IOU_LEVEL
            pcap = DEFAULT.cap_height * side / 2.0  # the cap height in the traced image's pixels
            rows["potrace_bicubic4x"].append((iou(cov, t), *turning(prec, pcap), sum(len(a) for op, a in prec)))
    out = {"glyphs": int(len(idx)), "refine_steps": refine_steps, "fit_s_per_glyph": fit_s, **extra}
    if keep_outlines:
        out["outlines"] = outlines
    true_turn = np.array([r[1] for r in rows["true"]])
    for name, r in rows.items():
        if not r:
            continue
        a = np.array(r, dtype=float)
        per_font = {}
        for f, v in zip(fonts, a[:, 0]):
            per_font.setdefault(int(f), []).append(v)
        out[name] = {"iou_mean": float(a[:, 0].mean()), "iou_p5": float(np.percentile(a[:, 0], 5)),
                     "iou_worst_font": float(min(np.mean(v) for v in per_font.values())),
                     "turning_vs_true": float(np.mean(a[:, 1]) / np.mean(true_turn) - 1.0),
                     "sharp_turns": float(a[:, 2].mean()), "points": float(a[:, 3].mean())}
    return out


# --------------------------------------------------------------------------- one-shot style transfer

#: Seed of the reference letters drawn for ``evaluate transfer``.
TRANSFER_SEED = 4321
#: Latent kNN baseline: training fonts whose reference letter is nearest the reference, in pixels.
KNN_K = 4
#: Blur of the blurred nearest-font retrieval, pixels.
RETRIEVAL_BLUR = 1.5


def _blur(x: np.ndarray, sigma: float) -> np.ndarray:
    from scipy.ndimage import gaussian_filter

    return gaussian_filter(x, sigma=(0,) * (x.ndim - 2) + (sigma, sigma))


def _nearest(train_glyphs: np.ndarray, ref: np.ndarray, k: int = 1) -> np.ndarray:
    """Indices of the k training glyphs (T, S, S) nearest ``ref`` (S, S), L2 on pixels."""
    d = ((train_glyphs.reshape(len(train_glyphs), -1) - ref.reshape(1, -1)) ** 2).sum(1)
    return np.argsort(d)[:k]




#: The content reference font (the content floor row: every letter as this font draws it).
CONTENT_FONT = "gf-abeezee-400-normal.ttf"
#: Soft kNN over codes: the nearest SOFT_KNN_K bank fonts, weights softmax(-d^2 / (SOFT_KNN_TAU d^2_min)).
SOFT_KNN_K = 32
SOFT_KNN_TAU = 0.5


@torch.no_grad()
def _code_retrieval_rows(model, truth: np.ndarray, refs: list[str], few: list[list[str]], chars: str, score) -> dict:
    """Training-free rows in the latent space of the latent transfer model's bank (the training glyphs'
    codes): kNN + offset with the model's K neighbours by code distance (the model before training,
    one and ``len(few[0])`` references), and soft kNN + offset over SOFT_KNN_K neighbours."""
    S = truth.shape[-1]
    bank = model.bank()
    idx = torch.arange(len(chars))

    def decoded(codes):
        return implicit.exact_raster(model.recon.decode(codes), S).numpy()

    def refs_of(k, letters):
        x = torch.from_numpy(truth[k][[chars.index(c) for c in letters]][:, None])
        return model.encode(x), torch.tensor([chars.index(c) for c in letters])

    rows = {}
    for name, sets in (("code_knn_offset", [[r] for r in refs]), (f"code_knn_offset_{len(few[0])}shot", few)):
        out = []
        for k, letters in enumerate(sets):
            z, ri = refs_of(k, letters)
            nn_idx = model.nearest(z, ri)
            base = torch.stack([model.baseline(nn_idx.expand(len(idx), -1), z[j].expand(len(idx), -1),
                                               ri[j].expand(len(idx)), idx) for j in range(len(ri))]).mean(0)
            out.append(decoded(base))
        rows[name] = score(np.stack(out), truth)
    out = []
    for k, r in enumerate(refs):
        z, ri = refs_of(k, [r])
        d = ((bank[:, ri[0]] - z[0]) ** 2).sum(-1)
        dk, ik = torch.topk(d, min(SOFT_KNN_K, len(d)), largest=False)
        w = torch.softmax(-dk / (SOFT_KNN_TAU * dk[0].clamp_min(1e-9)), 0)[:, None, None]
        base = (w * bank[ik]).sum(0)  # (C, latent)
        out.append(decoded(base + (z[0] - base[ri[0]])))
    rows["soft_knn_offset"] = score(np.stack(out), truth)
    return rows


def evaluate_transfer(model, val: GlyphDataset, train: GlyphDataset | None = None, recon=None, n_fonts: int = 60,
                      refine_steps: tuple = (0,), few_shot: int = 4, vector_fonts: int = 0, perceptual=None) -> dict:
    """The one-shot table: for each of ``n_fonts`` val fonts (seeded), one seeded capital as the only
    reference, every character generated and scored against the font's true glyphs; with the
    training data, the training-free rows on the same references (content floor, nearest-font
    retrieval on pixels and blurred pixels, latent kNN + offset with ``recon``, oracle retrieval).

    The model's rows are what ``style-transfer`` writes: the reference letter itself then follows
    its image (``FOLLOW_REF_STEPS`` refinement steps); one row without that shows what it adds."""
    from ..models.inference import FOLLOW_REF_STEPS, transfer_params

    chars = model.cfg.chars
    if val.chars != chars:
        raise DataMismatchError(f"the validation data holds {val.chars!r}; the model generates {chars!r}")
    rng = np.random.default_rng(TRANSFER_SEED)
    fonts = np.sort(rng.choice(len(val), size=min(n_fonts, len(val)), replace=False))
    upper = "".join(c for c in chars if c.isupper()) or chars
    refs = [upper[i] for i in rng.integers(0, len(upper), size=len(fonts))]
    few = [list(rng.choice([c for c in upper if c != r], size=few_shot - 1, replace=False)) + [r] for r in refs]
    truth = val.images[fonts].astype(np.float32) / 255.0  # (F, C, S, S)
    S = val.size
    out = {"fonts": int(len(fonts)), "chars": chars, "reference_letters": "".join(refs)}

    def score(pred, target):
        return row_scores(pred, target, chars, upper, perceptual)

    def generate(ref_letters, steps, follow=0):
        preds, t0 = [], time.perf_counter()
        params = []
        for k, letters in enumerate(ref_letters):
            imgs = truth[k][[chars.index(c) for c in letters]]
            P = transfer_params(model, imgs, list(letters), chars, steps, follow)
            params.append(P)
            preds.append(implicit.exact_raster(torch.from_numpy(np.stack([P[c] for c in chars])), S).numpy())
        return np.stack(preds), params, (time.perf_counter() - t0) / len(ref_letters)

    rows = {}
    pred, _, sec = generate([[r] for r in refs], refine_steps[0])
    rows[f"model_refine{refine_steps[0]}_reference_letter_as_generated"] = {**score(pred, truth),
                                                                            "s_per_font": sec}
    for steps in refine_steps:
        pred, params, sec = generate([[r] for r in refs], steps, FOLLOW_REF_STEPS)
        rows[f"model_refine{steps}"] = {**score(pred, truth), "s_per_font": sec}
        if steps == refine_steps[0] and vector_fonts:
            vec = []
            for P in params[:vector_fonts]:
                vec.append(np.stack([1.0 - outline_coverage(glyph_outline(P[c]), S) for c in chars]))
            rows[f"written_refine{steps}"] = score(np.stack(vec), truth[:vector_fonts])
            rows[f"written_refine{steps}"]["fonts"] = vector_fonts
            rows[f"model_refine{steps}_same_fonts"] = score(pred[:vector_fonts], truth[:vector_fonts])
    pred, _, sec = generate([[f[0], f[-1]] for f in few], refine_steps[-1], FOLLOW_REF_STEPS)
    rows[f"model_2shot_refine{refine_steps[-1]}"] = {**score(pred, truth), "s_per_font": sec}
    pred, _, sec = generate(few, refine_steps[-1], FOLLOW_REF_STEPS)
    rows[f"model_{few_shot}shot_refine{refine_steps[-1]}"] = {**score(pred, truth), "s_per_font": sec}
    if hasattr(model, "content_glyphs"):
        content = model.content_glyphs[:, 0].numpy()
        rows["content_floor"] = score(np.broadcast_to(content, truth.shape), truth)
    if hasattr(model, "bank"):  # the training-free answers in the latent space, from the model's bank
        rows.update(_code_retrieval_rows(model, truth, refs, few, chars, score))
    if train is not None:
        if train.chars != chars:
            raise DataMismatchError("the training data must hold the model's characters")
        tr = train.images.astype(np.float32) / 255.0  # (T, C, S, S)
        if "content_floor" not in rows and CONTENT_FONT in [Path(p.split("#")[0]).name for p in train.paths]:
            k = [Path(p.split("#")[0]).name for p in train.paths].index(CONTENT_FONT)
            rows["content_floor"] = score(np.broadcast_to(tr[k], truth.shape), truth)
        ref_idx = [chars.index(r) for r in refs]
        near = np.stack([tr[_nearest(tr[:, ci], truth[k, ci])[0]] for k, ci in enumerate(ref_idx)])
        rows["nearest_font"] = score(near, truth)
        blur_near = []
        for k, ci in enumerate(ref_idx):
            cand = _blur(tr[:, ci], RETRIEVAL_BLUR)
            blur_near.append(tr[_nearest(cand, _blur(truth[k, ci][None], RETRIEVAL_BLUR)[0])[0]])
        rows["nearest_font_blurred"] = score(np.stack(blur_near), truth)
        small = tr.reshape(len(tr), len(chars), S // 2, 2, S // 2, 2).mean(axis=(3, 5)).reshape(len(tr), -1)
        oracle = []
        for k in range(len(fonts)):
            t_small = truth[k].reshape(len(chars), S // 2, 2, S // 2, 2).mean(axis=(2, 4)).reshape(-1)
            oracle.append(tr[int(np.argmin(((small - t_small) ** 2).sum(1)))])
        rows["oracle_font"] = score(np.stack(oracle), truth)
        if recon is not None:
            knn = []
            with torch.no_grad():
                for k, ci in enumerate(ref_idx):
                    nn_idx = _nearest(tr[:, ci], truth[k, ci], KNN_K)
                    z = recon.encoder(torch.from_numpy(tr[nn_idx].reshape(-1, 1, S, S))).view(KNN_K, len(chars), -1)
                    z_ref = recon.encoder(torch.from_numpy(truth[k, ci][None, None]))[0]
                    zc = z.mean(0) + (z_ref - z[:, ci].mean(0))  # (C, latent)
                    knn.append(implicit.exact_raster(recon.decode(zc), S).numpy())
            rows["latent_knn_offset"] = score(np.stack(knn), truth)
    out["rows"] = rows
    return out


def side_bearing_error(font_paths: list[str], chars: str) -> dict:
    """Mean absolute error (font units at the written cap height) of the side bearings written fonts
    get (the training fonts' medians per character) against each font's own, scaled to the same
    cap height; beside the error of one fixed side bearing for all (the convention's)."""
    from fontTools.pens.boundsPen import BoundsPen

    from ..fonts.outline import side_bearings
    from ..fonts.read import h_height, open_font_path

    ours, fixed, n = 0.0, 0.0, 0
    for path in font_paths:
        try:
            font = open_font_path(path)
            cmap, gs = font.getBestCmap(), font.getGlyphSet()
            k = DEFAULT.cap_height_units / h_height(font)
        except Exception:  # noqa: BLE001 - a font we cannot measure is left out
            continue
        for c in chars:
            g = gs[cmap[ord(c)]]
            bp = BoundsPen(gs)
            g.draw(bp)
            if bp.bounds is None:
                continue
            true_l, true_r = bp.bounds[0] * k, (g.width - bp.bounds[2]) * k
            l, r = side_bearings(c)
            ours += abs(l - true_l) + abs(r - true_r)
            fixed += abs(DEFAULT.side_bearing_units - true_l) + abs(DEFAULT.side_bearing_units - true_r)
            n += 2
    return {"per_character_medians": ours / max(n, 1), "fixed": fixed / max(n, 1), "bearings": n}


def true_kerning(path: str, pairs: list[str]) -> dict[str, float]:
    """A font's own adjustment of each pair (font units of that font), as a shaper applies it:
    the pair's advance with the ``kern`` feature (GPOS or the legacy table) minus without.
    Needs uharfbuzz (a development dependency)."""
    import uharfbuzz as hb

    from ..files import split_font_path

    file, index = split_font_path(path)
    face = hb.Face(hb.Blob.from_file_path(str(file)), index)
    font = hb.Font(face)
    out = {}
    for pair in pairs:
        widths = []
        for on in (True, False):
            buf = hb.Buffer()
            buf.add_str(pair)
            buf.guess_segment_properties()
            hb.shape(font, buf, {"kern": on})
            widths.append(sum(p.x_advance for p in buf.glyph_positions))
        out[pair] = float(widths[0] - widths[1])
    return out


def true_profiles(path: str, chars: str, settings=None):
    """Profiles (:mod:`glyph2vec.fonts.kerning`) of a font's own outlines and advances, scaled to the
    written cap height; (profiles, scale from that font's units to written units)."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen
    from fontTools.pens.transformPen import TransformPen

    from ..fonts.kerning import SCAN_BOTTOM, SCAN_TOP, KernSettings, profile, scan_lines

    settings = settings or KernSettings()
    _, gs, cmap, cap = _face(path)
    k = DEFAULT.cap_height_units / cap
    ys = scan_lines(SCAN_BOTTOM, SCAN_TOP, settings.pitch)
    out = {}
    for c in chars:
        if ord(c) not in cmap:
            continue
        g = gs[cmap[ord(c)]]
        rec = DecomposingRecordingPen(gs)
        g.draw(TransformPen(rec, (k, 0, 0, k, 0, 0)))
        out[c] = profile(rec.value, g.width * k, ys)
    return out, k


def kerning_error(pairs_true: list[dict], pairs_ours: list[dict], pairs: list[str]) -> dict:
    """Mean absolute error of pair adjustments (written font units) over fonts and ``pairs``,
    beside that of no kerning (the mean size of the true adjustments)."""
    errs, none = [], []
    for t, o in zip(pairs_true, pairs_ours):
        for p in pairs:
            if p in t:
                errs.append(abs(o.get((p[0], p[1]), 0) - t[p]))
                none.append(abs(t[p]))
    return {"ours": float(np.mean(errs)) if errs else float("nan"),
            "none": float(np.mean(none)) if none else float("nan"), "n": len(errs)}


# --------------------------------------------------------------------------- generated outlines

#: Character subsets the generated-outline measures are reported for.
SUBSETS = (("A–Z", str.isupper), ("a–z", str.islower), ("0–9", str.isdigit))


def _outline_measures(recording, cap_height: float) -> tuple[float | None, int, int]:
    """(wiggle, sharp turns, points) of one outline."""
    return (wiggle(recording, cap_height), turning(recording, cap_height)[1],
            sum(len(a) for op, a in recording if op != "closePath"))


def generated_outlines(transfer, recon, val: GlyphDataset, n_fonts: int = 12, jobs: int | None = None,
                       previous=None) -> dict:
    """Wiggle, sharp turns (> 45°) and points per glyph, per subset, of the outlines written from
    generated curves beside the true font's and vectorize's, on the first ``n_fonts`` of
    ``evaluate transfer``'s seeded val fonts and references:

    * ``style_transfer``: the font ``style-transfer`` writes from the one seeded capital;
    * ``vectorize``: the true glyphs (64×64) as ``vectorize`` writes them (the outline following
      the image); ``vectorize_no_follow``: the encoder's curves' own outline (``--no-follow``);
    * ``true``: the true font's outlines (wiggle against its own H's height).

    Also SSIM and L1 (0–255) of the written style-transfer font re-rendered at 64×64 against the true
    glyphs, per subset, and the outlines themselves (for FontForge). ``previous`` (OutlineSettings):
    the style-transfer font also written with these, as ``style_transfer_previous``. ``per_font``:
    each font's sharp turns per glyph, by method and for the true font."""
    from ..images.follow import follow_fields
    from ..files import split_font_path
    from ..models.inference import FOLLOW_REF_STEPS, transfer_params
    from ..fonts.outline import fit_outline_list

    chars = transfer.cfg.chars
    rng = np.random.default_rng(TRANSFER_SEED)  # the same draw as evaluate_transfer
    fonts = np.sort(rng.choice(len(val), size=min(60, len(val)), replace=False))
    upper = "".join(c for c in chars if c.isupper())
    refs = [upper[i] for i in rng.integers(0, len(upper), size=len(fonts))]
    fonts, refs = fonts[:n_fonts], refs[:n_fonts]
    S = val.size
    methods = ["style_transfer", "vectorize", "vectorize_no_follow"] + (["style_transfer_previous"] if previous else [])
    rows = {k: {name: [] for name, _ in SUBSETS} for k in methods + ["true"]}
    written = {k: {name: ([], []) for name, _ in SUBSETS} for k in ("style_transfer", "style_transfer_previous")}
    kept = {k: [] for k in methods}
    per_font = []
    for k, f in enumerate(fonts):
        truth = val.images[f].astype(np.float32) / 255.0  # (C, S, S)
        P = transfer_params(transfer, truth[[chars.index(refs[k])]], [refs[k]], chars, 0, FOLLOW_REF_STEPS)
        with torch.no_grad():
            enc = recon(torch.from_numpy(truth)[:, None])  # (C, v, p, 6)
        followed = follow_fields(enc, truth)
        outs = {"style_transfer": fit_outline_list([(P[c], c) for c in chars], jobs=jobs),
                "vectorize": fit_outline_list([(fl, c) for fl, c in zip(followed, chars)], jobs=jobs),
                "vectorize_no_follow": fit_outline_list([(enc[i].numpy(), c) for i, c in enumerate(chars)], jobs=jobs)}
        if previous:
            outs["style_transfer_previous"] = fit_outline_list([(P[c], c) for c in chars], previous, jobs)
        for name, o in outs.items():
            kept[name] += o
        caps = {name: (o[chars.index("H")].bounds[3] if "H" in chars and o[chars.index("H")].bounds else
                       DEFAULT.cap_height_units) for name, o in outs.items()}
        sharp = {name: [] for name in ["true"] + list(outs)}
        for i, c in enumerate(chars):
            sub = next(n for n, sel in SUBSETS if sel(c))
            measured = {"true": _outline_measures(*true_outline(val.paths[f], c))}
            measured.update({name: _outline_measures(o[i].recording, caps[name])
                             for name, o in outs.items() if o[i].recording})
            for name, m in measured.items():
                rows[name][sub].append(m)
                sharp[name].append(m[1])
            for name in written:
                if name in outs:
                    written[name][sub][0].append(1.0 - outline_coverage(outs[name][i], S))
                    written[name][sub][1].append(truth[i])
        per_font.append({"font": Path(split_font_path(val.paths[f])[0]).name, "reference": refs[k],
                         "sharp_turns": {name: float(np.mean(v)) for name, v in sharp.items()}})
    out = {"fonts": int(len(fonts)), "reference_letters": "".join(refs), "outlines": kept, "rows": {}, "written": {},
           "per_font": per_font}
    for name, subs in rows.items():
        out["rows"][name] = {}
        for sub, r in subs.items():
            a = np.array([(np.nan if w is None else w, s, p) for w, s, p in r], dtype=float)
            out["rows"][name][sub] = {"wiggle": float(np.nanmean(a[:, 0])), "sharp_turns": float(a[:, 1].mean()),
                                      "points": float(a[:, 2].mean()), "glyphs": int(len(a))}
    for name, subs in written.items():
        if name in methods:
            out["written"][name] = {sub: scores(np.stack(w), np.stack(t)) for sub, (w, t) in subs.items()}
    return out
