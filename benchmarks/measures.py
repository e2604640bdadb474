"""Measurements that only the bench and the tools make (they are not part of the installed tool): outline
quality of vectorize against the true fonts and potrace, side bearings, kerning against the true fonts'
(uharfbuzz), and the outlines of generated fonts. The library's own evaluation (``evaluate recon``,
``evaluate transfer``) stays in :mod:`glyph2vec.learning.evaluate`."""

from __future__ import annotations

import functools
import time
from pathlib import Path

import numpy as np
import torch

from glyph2vec.learning.baselines import potrace_cover, potrace_trace
from glyph2vec.learning.dataset import GlyphDataset
from glyph2vec.learning.evaluate import TRANSFER_SEED, sample_glyphs
from glyph2vec.learning.metrics import IOU_LEVEL, iou, scores, turning, wiggle
from glyph2vec.outlines.coverage import outline_coverage
from glyph2vec.outlines.fit import glyph_outline
from glyph2vec.models.inference import refine as refine_params
from glyph2vec.shapes import implicit
from glyph2vec.shapes.convention import DEFAULT


@functools.lru_cache(maxsize=64)
def _face(path: str):
    """(font, glyph set, cmap, cap height or None) of a font file (``path#index`` for collections),
    opened once however many of its glyphs are measured; the cap height is the top of its H."""
    from glyph2vec.fonts.read import h_height, open_font_path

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
    from glyph2vec.outlines.policy import OutlineSettings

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
        from glyph2vec.images.follow import departure, follow_fields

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


def side_bearing_error(font_paths: list[str], chars: str) -> dict:
    """Mean absolute error (font units at the written cap height) of the side bearings written fonts
    get (the training fonts' medians per character) against each font's own, scaled to the same
    cap height; beside the error of one fixed side bearing for all (the convention's)."""
    from fontTools.pens.boundsPen import BoundsPen

    from glyph2vec.outlines.fit import side_bearings
    from glyph2vec.fonts.read import h_height, open_font_path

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

    from glyph2vec.files import split_font_path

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

    from glyph2vec.fonts.kerning import SCAN_BOTTOM, SCAN_TOP, KernSettings, profile, scan_lines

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


#: Character subsets the generated-outline measures are reported for.
SUBSETS = (("A–Z", str.isupper), ("a–z", str.islower), ("0–9", str.isdigit))


def _outline_measures(recording, cap_height: float) -> tuple[float | None, int, int]:
    """(wiggle, sharp turns, points) of one outline."""
    return (wiggle(recording, cap_height), turning(recording, cap_height)[1],
            sum(len(a) for op, a in recording if op != "closePath"))


#: The cap height (pixels) a user's reference is drawn at in :func:`drawn_corners`.
USER_CAP_PX = 200


def drawn_corners(transfer, path: str, char: str):
    """The corners ``style-transfer`` reads from a font's letter drawn at a cap height of USER_CAP_PX (as a user
    gives a reference: a source with pixels for a canvas 4x finer), as a CornerStyle."""
    from benchmarks.drawings import _drawn
    from glyph2vec.outlines.corners import reference_style
    from glyph2vec.outlines.pipeline import fit_outline_list
    from glyph2vec.jobs.transfer import fine_references, read_references
    from glyph2vec.models.inference import FOLLOW_REF_STEPS, transfer_params

    gray = _drawn(path, char, USER_CAP_PX).astype(np.float32)
    images, given = read_references(transfer, [gray], [f"{char}.png"], char)
    P = transfer_params(transfer, np.stack(images), given, char, 0, FOLLOW_REF_STEPS)
    outline = fit_outline_list([(P[char], char)], jobs=1)[0]
    return reference_style([outline], images, given, fine_references([gray], given, [f"{char}.png"]))


def generated_outlines(transfer, recon, val: GlyphDataset, n_fonts: int = 12, jobs: int | None = None,
                       previous=None) -> dict:
    """Wiggle, sharp turns (> 45°) and points per glyph, per subset, of the outlines written from
    generated curves beside the true font's and vectorize's, on the first ``n_fonts`` of
    ``evaluate transfer``'s seeded val fonts and references:

    * ``style_transfer``: the font ``style-transfer`` writes from the one seeded capital (its convex corners
      drawn as the reference's are read: :func:`glyph2vec.outlines.corners.reference_style`);
    * ``vectorize``: the true glyphs (64×64) as ``vectorize`` writes them (the outline following
      the image); ``vectorize_no_follow``: the encoder's curves' own outline (``--no-follow``);
    * ``true``: the true font's outlines (wiggle against its own H's height).

    Also SSIM and L1 (0–255) of the written style-transfer font re-rendered at 64×64 against the true
    glyphs, per subset, and the outlines themselves (for FontForge). ``previous`` (OutlineSettings):
    the style-transfer font also written with these, as ``style_transfer_previous``. ``per_font``:
    each font's sharp turns per glyph, by method and for the true font, and the corner style read."""
    from glyph2vec.images.follow import follow_fields
    from glyph2vec.files import split_font_path
    from glyph2vec.models.inference import FOLLOW_REF_STEPS, transfer_params
    from glyph2vec.outlines.corners import reference_style
    from glyph2vec.outlines.pipeline import fit_outline_list

    chars = val.chars  # the characters the truth holds (the model draws them among others)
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
        ri = chars.index(refs[k])
        st = fit_outline_list([(P[c], c) for c in chars], jobs=jobs)
        style = reference_style([st[ri]], [truth[ri]], [refs[k]])  # the reference's corners, as style-transfer reads them
        outs = {"style_transfer": [style(o) for o in st],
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
                         "corners_drawn": drawn_corners(transfer, val.paths[f], refs[k]),
                         "sharp_turns": {name: float(np.mean(v)) for name, v in sharp.items()}, "corners": style})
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
