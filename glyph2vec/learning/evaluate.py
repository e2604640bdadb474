"""What ``glyph2vec evaluate`` measures: the reconstruction model (``evaluate recon``) and the one-shot
transfer model beside its training-free rows (``evaluate transfer``); the bench-only measures are in
``benchmarks/measures.py``.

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

from pathlib import Path
import time

import numpy as np
import torch

from ..shapes import implicit
from .dataset import GlyphDataset, same_glyphs
from ..outlines.fit import glyph_outline
from ..outlines.coverage import outline_coverage
from ..models.inference import refine as refine_params
from .baselines import potrace_coverage
from .metrics import IOU_LEVEL, iou, row_scores, scores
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


def _seeded_references(rng, n_val: int, n_fonts: int, chars: str) -> tuple[np.ndarray, list[str]]:
    """``evaluate transfer``'s draw: ``n_fonts`` val fonts (sorted) and one capital of each."""
    fonts = np.sort(rng.choice(n_val, size=min(n_fonts, n_val), replace=False))
    upper = "".join(c for c in chars if c.isupper()) or chars
    return fonts, [upper[i] for i in rng.integers(0, len(upper), size=len(fonts))]


def seeded_references(n_val: int, n_fonts: int, chars: str) -> tuple[np.ndarray, list[str]]:
    """The val fonts and reference capitals ``evaluate transfer --fonts n_fonts`` draws."""
    return _seeded_references(np.random.default_rng(TRANSFER_SEED), n_val, n_fonts, chars)


def font_topologies(path: str, chars: str) -> dict:
    """Each character's :class:`~glyph2vec.outlines.topology.Topology` in a font file (``path#index``),
    overlaps removed, specks and pinholes under the written outlines' least areas (speck 100, hole 1000
    square units at a cap height of 700) left out; characters the font lacks are not in it."""
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    from ..outlines.policy import CURVES, DEFAULT_SPECK_AREA
    from ..fonts.read import h_height, open_font_path
    from ..shapes.convention import DEFAULT
    from ..outlines.topology import recording_topology

    font = open_font_path(path)
    gs, cmap = font.getGlyphSet(), font.getBestCmap() or {}
    cap = h_height(font) or font["head"].unitsPerEm * 0.7
    k = (cap / DEFAULT.cap_height_units) ** 2
    out = {}
    for c in chars:
        if ord(c) in cmap:
            rec = DecomposingRecordingPen(gs)
            gs[cmap[ord(c)]].draw(rec)
            out[c] = recording_topology(rec.value, DEFAULT_SPECK_AREA * k, CURVES["hole_area"] * k)
    return out


def evaluate_topology(model, val: GlyphDataset, n_fonts: int = 30, settings: dict | None = None,
                      fonts=None, refs=None, keep: bool = False) -> dict:
    """Whole letters, glyph by glyph against the true font: for ``evaluate transfer``'s seeded val fonts
    and references (or ``fonts`` and ``refs`` given), every character generated from the one capital
    and outlined as ``style-transfer`` writes it, with each of ``settings`` (name -> OutlineSettings;
    default: the written defaults). A glyph is **broken** when it has more pieces than the true glyph,
    its **counter closed** when it has fewer counters (overlaps removed; specks and pinholes under the
    outline's least areas not counted). Per font: the letters of each, the true glyphs off their letters'
    usual topology (:func:`glyph2vec.outlines.mend.letter_topology`: more pieces, fewer counters or more
    than one counter more: texture holes, symbols, stencils), the seconds
    the outlines took; ``keep``: the outlines too."""
    from ..outlines.corners import reference_style
    from ..outlines.pipeline import fit_outline_list
    from ..outlines.policy import OutlineSettings
    from ..outlines.mend import least_units, letter_topology
    from ..models.inference import FOLLOW_REF_STEPS, transfer_params
    from ..outlines.topology import recording_topology

    chars = val.chars  # the characters the truth holds, each of them one the model draws
    unknown = [c for c in chars if c not in model.cfg.chars]
    if unknown:
        raise DataMismatchError(f"the validation data holds {''.join(unknown)!r}, which the model does not draw "
                                f"(it draws {model.cfg.chars!r})")
    settings = settings or {"written": OutlineSettings()}
    if fonts is None:
        fonts, refs = seeded_references(len(val), n_fonts, chars)
    least = least_units(OutlineSettings())
    rows = []
    for f, ref in zip(fonts, refs):
        truth = val.images[f].astype(np.float32) / 255.0
        true = font_topologies(val.paths[f], chars)
        P = transfer_params(model, truth[[chars.index(ref)]], [ref], chars, 0, FOLLOW_REF_STEPS)
        off = [c for c, t in true.items() if (w := letter_topology(c)) is not None
               and (t.pieces > w.pieces or not w.counters <= t.counters <= w.counters + 1)]
        row = {"font": Path(val.paths[f].split("#")[0]).name, "reference": ref, "glyphs": len(true),
               "true_off_letter": "".join(off)}
        for name, s in settings.items():
            t0 = time.perf_counter()
            outs = fit_outline_list([(P[c], c) for c in chars], s)
            ri = chars.index(ref)  # the reference's corners (round, or a pixel face's grid), as style-transfer reads them
            style = reference_style([outs[ri]], [truth[ri]], [ref])
            outs = [style(o) for o in outs]
            got = {c: recording_topology(o.recording, *least) for c, o in zip(chars, outs)}
            row[name] = {"seconds": time.perf_counter() - t0,
                         "broken": "".join(c for c in true if got[c].pieces > true[c].pieces),
                         "closed": "".join(c for c in true if got[c].counters < true[c].counters)}
            if keep:
                row[name]["outlines"] = dict(zip(chars, outs))
        rows.append(row)
    return {"fonts": len(rows), "chars": chars, "rows": rows}


def evaluate_transfer(model, val: GlyphDataset, train: GlyphDataset | None = None, recon=None, n_fonts: int = 60,
                      refine_steps: tuple = (0,), few_shot: int = 4, vector_fonts: int = 0, perceptual=None,
                      code_steps: int | None = None) -> dict:
    """The one-shot table: for each of ``n_fonts`` val fonts (seeded), one seeded capital as the only
    reference, every character generated and scored against the font's true glyphs; with the
    training data, the training-free rows on the same references (content floor, nearest-font
    retrieval on pixels and blurred pixels, latent kNN + offset with ``recon``, oracle retrieval).

    The model's rows are what ``style-transfer`` writes: a latent model's reference codes refined
    against their images (``code_steps``, default ``CODE_REFINE_STEPS``), and the reference letter itself
    then follows its image (``FOLLOW_REF_STEPS`` refinement steps); one row without that shows what it adds."""
    from ..models.inference import CODE_REFINE_STEPS, FOLLOW_REF_STEPS, transfer_params

    code_steps = CODE_REFINE_STEPS if code_steps is None else code_steps

    chars = model.cfg.chars
    if val.chars != chars:
        raise DataMismatchError(f"the validation data holds {val.chars!r}; the model generates {chars!r}")
    rng = np.random.default_rng(TRANSFER_SEED)
    fonts, refs = _seeded_references(rng, len(val), n_fonts, chars)
    upper = "".join(c for c in chars if c.isupper()) or chars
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
            P = transfer_params(model, imgs, list(letters), chars, steps, follow, code_steps=code_steps)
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


# --------------------------------------------------------------------------- generated outlines
