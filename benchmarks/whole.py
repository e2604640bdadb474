"""Bench part ``whole``: whole letters (pieces and counters) of one-shot fonts.

- **Topology** (`glyph2vec evaluate topology`, `learning.evaluate.evaluate_topology`): `evaluate
  transfer`'s 30 seeded val fonts and capitals, every character written from the one capital as
  `style-transfer` writes it, each glyph against the same glyph of the true font (overlaps removed,
  specks under 100 and holes under 1000 square units at a cap height of 700 not counted): **broken**
  when it has more pieces, **closed** when it has fewer counters. With the whole-letters step
  (`outlines.mend`: a glyph in more pieces or with fewer counters than its letter has in 85% of the
  training fonts is joined along its field's lowest way, its open counter sealed at the field's saddle,
  its filled counter opened at the field's highest hill, each only within 1.5 canvas pixels of zero)
  and without it (`TidySettings(join_depth=0, open_depth=0)`). Faces whose own glyphs are off their
  letters' usual topology in more than a third of the glyphs (texture holes, symbols, pixels touching
  at their corners) are counted apart.
- **Thin faces:** every val font whose hairline (the median over o O b d p q Q D C of the thinnest
  run of ink down the glyph's middle, on the 256 px dataset) is under 2 canvas pixels, from one seeded
  capital each; those under one canvas pixel are the issue's hairline faces.
- **Look at it:** `benchmarks/whole-200px.png`: the five faces the step changed most, and
  `benchmarks/whole-faces-200px.png`: a hairline serif, a pixel face, a round-ended face and a square face,
  each as its true font, then written without and with the step, at 200 px.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

SEEDED_FONTS = 30
#: Faces with a hairline under this many canvas pixels are measured too; under HAIRLINE_PX they are
#: the issue's hairline faces.
THIN_PX = 2.0
HAIRLINE_PX = 1.0
HAIRLINE_LETTERS = "oObdpqQDC"
#: A face whose own glyphs are off their letters' usual topology in more than this share is counted apart.
ASIDE_SHARE = 1 / 3
#: The contact sheet: the faces the step changed most (of those not counted apart), this many.
SHEET_FACES = 5
SHEET_TEXT = "Rabegkmp 2349"
#: The faces the issue asks to look at (the outline face: the outline references' sheet of the part
#: ``drawings``, ``benchmarks/outline-refs-200px.png``).
FACES = (("a hairline serif", "gf-noto-serif-hk-300-normal.ttf"), ("a pixel face", "deb-8-bit-limit-brk-regular.ttf"),
         ("a round-ended face", "deb-comic-neue-regular.otf"), ("a square face", "gf-zen-dots-400-normal.ttf"))
SEED = 35


def hairline_px(images: np.ndarray, chars: str) -> float:
    """A face's hairline in canvas pixels of the 64×64 model, from its glyphs at 256 px (C, S, S): the
    median over :data:`HAIRLINE_LETTERS` of the thinnest run of ink down each glyph's middle column."""
    runs = []
    scale = images.shape[-1] / 64
    for c in HAIRLINE_LETTERS:
        ink = images[chars.index(c)] < 128
        cols = np.nonzero(ink.any(0))[0]
        if not cols.size:
            continue
        col = ink[:, (cols.min() + cols.max()) // 2].astype(int)
        edges = np.diff(np.concatenate([[0], col, [0]]))
        starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
        if starts.size:
            runs.append((ends - starts).min() / scale)
    return float(np.median(runs)) if runs else float("inf")


def _settings():
    from glyph2vec.outlines.policy import OutlineSettings, TIDY_CURVES

    return {"without": OutlineSettings(tidy=replace(TIDY_CURVES, join_depth=0.0, open_depth=0.0)),
            "with": OutlineSettings()}


def _totals(rows: list, name: str) -> tuple[int, int, int]:
    return (sum(len(r[name]["broken"]) for r in rows), sum(len(r[name]["closed"]) for r in rows),
            sum(r["glyphs"] for r in rows))


def _aside(row) -> bool:
    return len(row["true_off_letter"]) > ASIDE_SHARE * row["glyphs"]


def _table(lines: list, rows: list, hairlines: dict | None = None) -> None:
    head = "| font (reference) | " + ("hairline px | " if hairlines else "") + \
        "true glyphs off their letters | broken without / with | closed without / with |"
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        if not (r["without"]["broken"] or r["without"]["closed"] or r["with"]["broken"] or r["with"]["closed"]
                or _aside(r)):
            continue
        h = f"{hairlines[r['font']]:.2f} | " if hairlines else ""
        mark = " (apart)" if _aside(r) else ""
        lines.append(f"| {r['font']} ({r['reference']}){mark} | {h}{len(r['true_off_letter'])} | "
                     f"{r['without']['broken'] or '—'} / {r['with']['broken'] or '—'} | "
                     f"{r['without']['closed'] or '—'} / {r['with']['closed'] or '—'} |")
    lines.append("")


def _summary(rows: list) -> str:
    kept = [r for r in rows if not _aside(r)]
    parts = []
    for label, group in (("all", rows), ("without the faces counted apart", kept)):
        b0, c0, n = _totals(group, "without")
        b1, c1, _ = _totals(group, "with")
        if n:
            parts.append(f"{label} ({len(group)} fonts, {n} glyphs): broken {b0} ({b0 / n:.1%}) → **{b1} ({b1 / n:.1%})**, "
                         f"closed {c0} ({c0 / n:.1%}) → **{c1} ({c1 / n:.1%})**")
    return "; ".join(parts)


def _changed(row) -> int:
    return sum(len(row["without"][k]) - len(row["with"][k]) for k in ("broken", "closed"))


def contact_sheet(rows: list, out: Path, px: int = 200, faces: tuple | None = None) -> None:
    """The :data:`SHEET_FACES` faces of ``rows`` (outlines kept) the step changed most, or the ``faces``
    ((what it is, font file name), ...) among them: each as its true font, then written without and with
    the whole-letters step, :data:`SHEET_TEXT` at ``px``."""
    from PIL import Image, ImageDraw

    from benchmarks.drawings import save_stacked
    from glyph2vec.fonts.read import open_font_path, render_font
    from glyph2vec.fonts.write import write_font

    def line(font) -> Image.Image:
        g = render_font(font, SHEET_TEXT.replace(" ", ""), px)
        crops = []
        for im in g.images:
            m = np.asarray(im) < 128
            cols = np.nonzero(m.any(axis=0))[0]
            crops.append(m[:, cols.min():cols.max() + 1] if cols.size else m[:, : px // 4])
        gap = np.zeros((px, px // 12), bool)
        return Image.fromarray(np.uint8(np.where(np.hstack([x for c in crops for x in (c, gap)]), 0, 255)))

    tiles = []
    with tempfile.TemporaryDirectory() as d:
        kept = [r for r in rows if "outlines" in r["with"]]
        if faces is None:
            chosen = [("", r) for r in sorted((r for r in kept if not _aside(r)), key=_changed,
                                              reverse=True)[:SHEET_FACES]]
        else:
            chosen = [(what + ", ", r) for what, name in faces for r in kept if r["font"] == name][:len(faces)]
        for what, r in chosen:
            imgs = [line(open_font_path(r["path"]))]
            for name in ("without", "with"):
                path = Path(d) / f"{name}.ttf"
                write_font(r[name]["outlines"], path)
                imgs.append(line(open_font_path(str(path))))
            w = max(i.width for i in imgs)
            tile = Image.new("L", (w, 3 * px + 60), 255)
            for k, im in enumerate(imgs):
                tile.paste(im, (0, 20 + k * (px + 10)))
            ImageDraw.Draw(tile).text((2, 2), f"{what}{r['font']} from its {r['reference']}: true font / written without "
                                              "the whole-letters step / with it", fill=0)
            tiles.append(tile)
    if tiles:
        save_stacked(tiles, out)


def bench_whole(lines: list[str], transfer_ckpt: Path) -> None:
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.learning.evaluate import evaluate_topology, seeded_references
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import TRANSFER_KINDS

    lines += ["## Whole letters", ""]
    val62, val256 = Path("data/val62.npz"), Path("data/val62_256.npz")
    if not (transfer_ckpt.exists() and val62.exists() and val256.exists()):
        lines += [f"Skipped: {transfer_ckpt}, {val62} or {val256} not found.", ""]
        return
    model = load_checkpoint(transfer_ckpt, TRANSFER_KINDS)[0]
    val, hi = load_dataset(val62), load_dataset(val256)
    t = time.time()
    seeded = evaluate_topology(model, val, SEEDED_FONTS, _settings(), keep=True)
    t_seeded = time.time() - t
    for r, f in zip(seeded["rows"], seeded_references(len(val), SEEDED_FONTS, val.chars)[0]):
        r["path"] = val.paths[f]
    hair = {Path(p.split("#")[0]).name: hairline_px(hi.images[k], hi.chars) for k, p in enumerate(hi.paths)}
    thin = [k for k, p in enumerate(val.paths) if hair.get(Path(p.split("#")[0]).name, np.inf) < THIN_PX]
    rng = np.random.default_rng(SEED)
    upper = "".join(c for c in val.chars if c.isupper())
    refs = [upper[i] for i in rng.integers(0, len(upper), size=len(thin))]
    t = time.time()
    thin_rows = evaluate_topology(model, val, fonts=thin, refs=refs, settings=_settings(), keep=True)["rows"]
    for r, f in zip(thin_rows, thin):
        r["path"] = val.paths[f]
    t_thin = time.time() - t
    lines += [__doc__.split("\n\n", 1)[1].strip(), "", "Command: `make bench ONLY=whole`.", ""]
    secs = {name: np.mean([r[name]["seconds"] for r in seeded["rows"]]) for name in ("without", "with")}
    lines += [f"### The 30 seeded fonts ({t_seeded:.0f} s; letters {''.join(r['reference'] for r in seeded['rows'])})", "",
              _summary(seeded["rows"]) + ".", "",
              "Fonts with any broken or closed glyph (letters listed), or counted apart:", ""]
    _table(lines, seeded["rows"])
    lines += [f"Outline time a font (62 glyphs, both cores): {secs['without']:.2f} s without the step, "
              f"{secs['with']:.2f} s with it.", ""]
    hairline = [r for r in thin_rows if hair[r["font"]] < HAIRLINE_PX]
    lines += [f"### Thin faces ({t_thin:.0f} s): {len(thin_rows)} val fonts with a hairline under {THIN_PX:g} canvas "
              f"pixels, {len(hairline)} under {HAIRLINE_PX:g} ({', '.join(r['font'] for r in hairline) or 'none'})", "",
              _summary(thin_rows) + ".", ""]
    if hairline:
        lines += [f"Under {HAIRLINE_PX:g} canvas pixel: " + _summary(hairline) + ".", ""]
    _table(lines, thin_rows, hair)
    sheet = Path("benchmarks/whole-200px.png")
    contact_sheet(seeded["rows"] + thin_rows, sheet)
    faces = Path("benchmarks/whole-faces-200px.png")
    contact_sheet(seeded["rows"] + thin_rows, faces, faces=FACES)
    lines += [f"Contact sheets: `{sheet}` (the five faces the step changed most); `{faces}` ("
              + ", ".join(f"{what}: {name}" for what, name in FACES) + "; the outline face: "
              "`benchmarks/outline-refs-200px.png`).", ""]
