"""The jobs the commands run, above the geometry and the models: export, vectorize, style-transfer,
preprocess; the output-path rule (exists, ``--force``, folder) and the one font writer.

What the models are asked lives in :mod:`glyph2vec.models.inference`. Nothing here prints; the CLI
reports. Functions take and return value types.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from ..images import normalize
from ..shapes.convention import DEFAULT, Convention
from ..shapes.curves import Curves, save_curves
from ..files import char_from_filename, file_stem, write_atomic
from ..shapes.contours import SampledField
from ..images.follow import FollowSettings, follow_fields
from ..fonts.fontio import FIXED_TIMESTAMP, GlyphOutline, OutlineSettings, glyph_outline, svg_document, write_font
from ..errors import InputError
from ..images.normalize import IMAGE_SUFFIXES
from ..models.inference import (FOLLOW_REF_STEPS, default_transfer_checkpoint, encode, recognise, refine,
                        transfer_params)


# --------------------------------------------------------------------------- export


#: Fewer glyphs than this are fitted in this process (starting workers would cost more than it saves).
PARALLEL_MIN_GLYPHS = 8


def _worker_init() -> None:
    torch.set_num_threads(1)  # a forked worker must not use the parent's thread pool


def _outline_job(job: tuple) -> GlyphOutline:
    params, settings, char = job
    return glyph_outline(params, DEFAULT, settings, char)


def fit_outlines(params: dict, settings: OutlineSettings = OutlineSettings(), jobs: int | None = None) -> dict:
    """{char: P} -> {char: outline} (:func:`fit_outline_list`)."""
    chars = list(params)
    return dict(zip(chars, fit_outline_list([(params[c], c) for c in chars], settings, jobs)))


def fit_outline_list(items: list, settings: OutlineSettings = OutlineSettings(), jobs: int | None = None) -> list:
    """[(P or a sampled field, char or None)] -> outlines, fitted over ``jobs`` forked worker processes (default: the
    CPUs this process may use; 1: here). The outlines are the same as fitted one by one."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    jobs = jobs or len(os.sched_getaffinity(0))
    if jobs <= 1 or len(items) < PARALLEL_MIN_GLYPHS or "fork" not in multiprocessing.get_all_start_methods():
        return [glyph_outline(P, DEFAULT, settings, c) for P, c in items]
    with ProcessPoolExecutor(min(jobs, len(items)), mp_context=multiprocessing.get_context("fork"),
                             initializer=_worker_init) as pool:
        return list(pool.map(_outline_job, [(P if isinstance(P, SampledField) else np.asarray(P), settings, c) for P, c in items],
                             chunksize=max(1, len(items) // (4 * jobs))))


def outlines(curves: Curves, settings: OutlineSettings = OutlineSettings()) -> dict[str, GlyphOutline]:
    return fit_outlines(curves.glyphs, settings)


def export(curves: Curves, output: Path, family: str = "Glyph2vec", style: str = "Regular",
           settings: OutlineSettings = OutlineSettings(), timestamp: int | None = FIXED_TIMESTAMP,
           kern: bool = True, ufo_curves: str = "quadratic") -> list[Path]:
    """Write a font (by suffix: .ttf .otf .woff2 .ufo) or, for a directory, one SVG per glyph."""
    return export_outlines(outlines(curves, settings), output, family=family, style=style, timestamp=timestamp,
                           kern=kern, ufo_curves=ufo_curves)


def export_outlines(outs: dict[str, GlyphOutline], output: Path, family: str = "Glyph2vec", style: str = "Regular",
                    timestamp: int | None = FIXED_TIMESTAMP, kern: bool = True, pairs: dict | None = None,
                    ufo_curves: str = "quadratic", source: dict | None = None) -> list[Path]:
    """Outlines -> a font (by suffix) or one SVG per glyph into a directory; ``pairs``: the kerning to
    write instead of the outlines' own (a UFO's)."""
    output = Path(output)
    suffix = output.suffix.lower()
    if suffix in FONT_SUFFIXES:
        write_outlines(outs, output, suffix[1:], family=family, style=style, timestamp=timestamp, kern=kern,
                       pairs=pairs, ufo_curves=ufo_curves, source=source)
        return [output]
    if suffix:
        raise InputError(f"{output}: unknown output type {suffix!r} (use .ttf, .otf, .woff2, .ufo or a directory)")
    output.mkdir(parents=True, exist_ok=True)
    written = []
    for ch, o in outs.items():
        path = output / f"{svg_name(ch)}.svg"
        write_atomic(path, svg_document(o))
        written.append(path)
    return written


#: Font formats every writer takes (the suffix of the output names it).
FONT_FORMATS = ("ttf", "otf", "woff2", "ufo")
FONT_SUFFIXES = tuple("." + f for f in FONT_FORMATS)


def write_outlines(outs: dict[str, GlyphOutline], path: Path, fmt: str, family: str = "Glyph2vec",
                   style: str = "Regular", timestamp: int | None = FIXED_TIMESTAMP, kern: bool = True,
                   pairs: dict | None = None, ufo_curves: str = "quadratic", source: dict | None = None) -> None:
    """The one font writer of the jobs: a binary font (fontio) or a UFO source (ufo), atomically."""
    if fmt == "ufo":
        from ..fonts.ufo import write_ufo

        write_ufo(outs, path, family=family, style=style, kern=kern, curves=ufo_curves, source=source,
                  pairs=pairs)
    else:
        write_font(outs, path, fmt, family=family, style=style, timestamp=timestamp, kern=kern, pairs=pairs)


def svg_name(ch: str) -> str:
    """File stem of a character's SVG (the one naming rule, :func:`glyph2vec.files.file_stem`)."""
    return file_stem(ch)


# --------------------------------------------------------------------------- images


def load_glyph_image(path: Path, convention: Convention = DEFAULT, char: str | None = None) -> np.ndarray:
    """Read one image as a glyph in the dataset convention: float32 (S, S), paper = 1.

    Its letter (``char``, else the file name's) places it; see :mod:`glyph2vec.images.normalize`."""
    return load_glyph_images([path], convention, [char])[0]


def load_glyph_images(paths: list[Path], convention: Convention = DEFAULT,
                      chars: list[str | None] | None = None) -> list[np.ndarray]:
    """Read one font's images, sharing one scale (see :mod:`glyph2vec.images.normalize`)."""
    chars = chars or [None] * len(paths)
    chars = [ch if ch is not None else char_from_filename(p) for p, ch in zip(paths, chars)]
    return normalize.load_glyph_images(list(paths), chars, convention)


def collect_images(inputs) -> list[Path]:
    out = []
    for item in inputs:
        item = Path(item)
        if item.is_dir():
            out += sorted(p for p in item.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())
        else:
            out.append(item)
    return out


# --------------------------------------------------------------------------- jobs


@dataclass
class JobReport:
    """What a batch job wrote and which inputs failed (each failure: one line naming the file)."""

    written: list = field(default_factory=list)  # paths written
    failures: list = field(default_factory=list)  # "path: problem"
    glyphs: int = 0
    timings: dict = field(default_factory=dict)  # stage -> seconds
    notes: list = field(default_factory=list)  # "path: what was decided" (e.g. a recognised letter)


def refuse_overwrite(path: Path, force: bool) -> None:
    """The one overwrite rule: nothing that exists is written over without ``force``."""
    if Path(path).exists() and not force:
        raise InputError(f"{path}: already exists (use --force to overwrite)")


def check_writable(path: Path, force: bool) -> None:
    """An output file (or a UFO folder) may be written: not a plain folder, not there already
    (unless ``force``: :func:`refuse_overwrite`), in a folder that exists and is writable."""
    path = Path(path)
    if path.is_dir() and path.suffix.lower() != ".ufo":  # a UFO is a folder
        raise InputError(f"{path}: a folder; give a file name")
    refuse_overwrite(path, force)
    if not path.parent.exists():
        raise InputError(f"{path}: the folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK):
        raise InputError(f"{path}: the folder {path.parent} is not writable")


def make_output_dir(path: Path) -> None:
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{path}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK):
        raise InputError(f"{path}: the folder is not writable")


def plan_names(paths: list[Path]) -> tuple[list[tuple[Path, str | None, str]], list[str]]:
    """Each input's (path, character or None, output stem), and the inputs refused because their output
    name would clash (case-insensitively) with an earlier input's. Stems come from the naming rule,
    or from the input's own file name with anything unsafe replaced, so they cannot leave the folder."""
    plan, clashes, taken = [], [], {}
    for p in paths:
        ch = char_from_filename(p)
        stem = file_stem(ch) if ch is not None else _safe_stem(Path(p).stem)
        key = stem.casefold()
        if key in taken:
            clashes.append(f"{p}: would write the same {stem}.svg as {taken[key]} (skipped)")
            continue
        taken[key] = p
        plan.append((Path(p), ch, stem))
    return plan, clashes


def _safe_stem(name: str) -> str:
    out = "".join(c if (c.isascii() and (c.isalnum() or c in "-_+")) else "_" for c in name)
    return out[:120] or "_"


def refuse_existing(targets: list[Path], force: bool) -> None:
    """Files about to be written into a folder (which may not exist yet): :func:`refuse_overwrite`
    for each, before any is written."""
    for t in targets:
        refuse_overwrite(t, force)


def accept_readings(guesses: list, where: list[str], taken: set, noun: str, hint, notes: list,
                    confident_notes: bool = True) -> list[str | None]:
    """The classifier's readings of images, most confident first: an uncertain one (under
    LOW_CONFIDENCE) or one of a letter already ``taken`` is noted and left out (None); ``where`` names
    each image in the notes, ``hint(char)`` says how to name it instead."""
    out = [None] * len(guesses)
    for k in sorted(range(len(guesses)), key=lambda k: -guesses[k].probability):
        r = guesses[k]
        if r.probability < LOW_CONFIDENCE:
            notes.append(f"{where[k]}: looks like {r.char!r} (p = {r.probability:.2f}), too uncertain: "
                         f"left out of the font ({hint(r.char)})")
        elif r.char in taken:
            notes.append(f"{where[k]}: read as {r.char!r} (p = {r.probability:.2f}), which another {noun} "
                         "already is: left out of the font")
        else:
            out[k] = r.char
            taken.add(r.char)
            if confident_notes:
                notes.append(f"{where[k]}: read as {r.char!r} (p = {r.probability:.2f})")
    return out


def read_font_images(plan: list, report: JobReport, fail_fast: bool, recogniser=None, most_detail: int = 1) -> list:
    """Read and normalise one font's planned inputs (one scale): [(path, char, stem, image, fine)] of
    the good ones (``fine``: the image on a canvas as much finer as its pixels allow, at most
    ``most_detail`` times, or None: :func:`normalize.normalise_fine`; always None at 1); each bad one's error goes to ``report.failures``
    (``fail_fast``: raised).

    ``recogniser`` (a transfer model with a classifier): images whose names name no character are
    read by it; a confident reading (not a letter another input already names) makes the image
    that letter, placed with the rest of the font; the readings go to ``report.notes``."""
    grays = normalize.read_all([p for p, _, _ in plan])
    chars = [ch for _, ch, _ in plan]
    images = normalize.normalise_fine([(g, ch, str(p)) for g, ch, (p, _, _) in zip(grays, chars, plan)],
                                      most_detail=most_detail)
    unnamed = [k for k, (img, ch) in enumerate(zip(images, chars)) if ch is None and not isinstance(img, InputError)]
    if recogniser is not None and unnamed:
        guesses = recognise(recogniser, np.stack([images[k][0] for k in unnamed]))
        readings = accept_readings(guesses, [str(plan[k][0]) for k in unnamed], {c for c in chars if c is not None},
                                   "input", lambda c: f"name the file, e.g. {file_stem(c)}.png", report.notes)
        for k, c in zip(unnamed, readings):
            chars[k] = c
        images = normalize.normalise_fine([(g, ch, str(p)) for g, ch, (p, _, _) in zip(grays, chars, plan)],
                                          most_detail=most_detail)
    good = []
    for (p, _, stem), ch, img in zip(plan, chars, images):
        if isinstance(img, InputError):
            if fail_fast:
                raise img
            report.failures.append(str(img))
        else:
            good.append((p, ch, stem, *img))
    return good


def sheet_of(path: Path):
    """The image split into its glyphs (a :class:`~glyph2vec.images.sheet.Sheet`) when it holds several:
    glyphs side by side, or rows of them (a stencil letter's pieces stand in one row); else None."""
    from ..images.sheet import split_sheet

    gray = normalize.read_image(path)
    a, _ = normalize.fix_polarity(gray)
    mask = normalize.ink_mask(normalize.flatten_background(a))
    if not mask.any():
        return None
    side_by_side = normalize.glyph_count_problem(mask) is not None
    try:
        page = split_sheet(gray, str(path))
    except InputError:
        if side_by_side:
            raise
        return None
    rows = np.bincount([g.row for g in page.glyphs])
    return page if side_by_side or int((rows >= 2).sum()) >= 2 else None


def read_sheet(path: Path, chars: str | None, report: JobReport, recogniser=None, most_detail: int = 1,
               page=None):
    """One page of letters (``page``: already split, else split here) -> (the split
    :class:`~glyph2vec.images.sheet.Sheet`, its labels, and the good glyphs as :func:`read_font_images`
    gives them: [(path, char, stem, canvas, fine)]).

    ``chars``: the letters in reading order (whitespace ignored); the count must match. Without it
    each glyph is read by ``recogniser``; an uncertain or repeated reading is reported and its glyph
    kept out of the font (its SVG is named by its place, row and column)."""
    from ..images import sheet as sh

    name = str(path)
    page = page if page is not None else sh.split_sheet(normalize.read_image(path), name)
    if chars is not None:
        from ..learning.dataset import parse_chars

        letters = list(parse_chars("".join(chars.split())))  # whitespace ignored; set names allowed
        sh.check_count(page, letters, name)
        given = list(letters)
    else:
        if recogniser is None:
            raise InputError(f"{name}: {len(page.glyphs)} glyphs on the page; name them in reading order "
                             "with --chars (the classifier is off)")
        unknown = [c for c, _ in sh.place_glyphs(page, [None] * len(page.glyphs))]
        guesses = recognise(recogniser, np.stack(unknown))
        where = [f"{name}: row {g.row + 1}, glyph {_column(page, k) + 1}" for k, g in enumerate(page.glyphs)]
        given = accept_readings(guesses, where, set(), "glyph", lambda c: "name the letters with --chars",
                                report.notes, confident_notes=False)
        report.notes.append(f"{name}: read {sum(c is not None for c in given)} of {len(page.glyphs)} glyphs "
                            "by the classifier")
    placed = sh.place_glyphs(page, given, most_detail=most_detail)
    stem = _safe_stem(Path(path).stem)
    good, labels = [], []
    for k, (c, (canvas, fine)) in enumerate(zip(given, placed)):
        g = page.glyphs[k]
        out_stem = file_stem(c) if c is not None else f"{stem}-row{g.row + 1}-{_column(page, k) + 1:02d}"
        good.append((Path(path), c, out_stem, canvas, fine))
        labels.append(c if c is not None else "?")
    return page, labels, good


def _column(page, k: int) -> int:
    """The place of glyph k within its row (0: leftmost)."""
    row = page.glyphs[k].row
    return sum(1 for g in page.glyphs[:k] if g.row == row)


def vectorize(model, paths: list[Path], output: Path, font: Path | None = None, refine_steps: int = 0,
              settings: OutlineSettings = OutlineSettings(), force: bool = False, fail_fast: bool = False,
              family: str = "Glyph2vec", style: str = "Regular", kern: bool = True, recogniser=None,
              follow: FollowSettings | None = FollowSettings(),
              ufo_curves: str = "quadratic", sheet_chars: str | None = None,
              preview: Path | None = None) -> JobReport:
    """Glyph images of one font -> one SVG each, ``curves.json`` and optionally a font.

    The outlines follow the images where the model's curves do not (:mod:`glyph2vec.images.follow`;
    a drawing with more pixels than the canvas is followed at its own resolution, up to
    ``follow.most_detail`` times finer, where it is sure of its edges; ``follow`` None: the curves'
    own outline); ``curves.json`` holds the curves.
    The images share one scale (:mod:`glyph2vec.images.normalize`); bad inputs are listed in the report
    and skipped (``fail_fast``: the first one raises). Images whose names name no character are
    read by ``recogniser`` when given (:func:`read_font_images`). One image holding several glyphs
    (or any image with ``sheet_chars``, its letters in reading order) is a sheet, split into its
    glyphs (:func:`read_sheet`); ``preview``: the sheet with each glyph boxed and labelled. Nothing
    existing is overwritten without ``force``; every file is written atomically."""
    t0 = time.perf_counter()
    report = JobReport()
    page = sheet_of(paths[0]) if sheet_chars is None and len(paths) == 1 else None
    sheet_mode = sheet_chars is not None or page is not None
    if sheet_mode and len(paths) != 1:
        raise InputError(f"--chars names the letters of one sheet; {len(paths)} images were given")
    if preview is not None and not sheet_mode:
        raise InputError(f"{preview}: --preview shows how a sheet was split; give one image of several glyphs")
    for out in [font, preview]:
        if out is not None:
            check_writable(out, force)
    if font is not None and Path(font).suffix.lower() not in FONT_SUFFIXES:
        raise InputError(f"{font}: unknown font type {Path(font).suffix!r} (use .ttf, .otf, .woff2 or .ufo)")
    curves_path = Path(output) / "curves.json"
    most_detail = follow.most_detail if follow is not None else 1
    if sheet_mode:
        page, labels, good = read_sheet(paths[0], sheet_chars, report, recogniser, most_detail, page)
        refuse_existing([curves_path] + [Path(output) / f"{g[2]}.svg" for g in good], force)
        make_output_dir(output)
    else:
        plan, clashes = plan_names(paths)
        report.failures += clashes
        if fail_fast and clashes:
            raise InputError(clashes[0])
        refuse_existing([curves_path] + [Path(output) / f"{stem}.svg" for _, _, stem in plan], force)
        make_output_dir(output)
        good = read_font_images(plan, report, fail_fast, recogniser, most_detail)
    report.timings["read"] = time.perf_counter() - t0
    if preview is not None:
        from ..images.sheet import preview_png

        preview_png(page, labels, preview)
        report.written.append(Path(preview))
    glyphs, outlines_by_char = {}, {}
    if good:
        t = time.perf_counter()
        batch = np.stack([g[3] for g in good])
        P = refine(model, encode(model, batch), batch, refine_steps)
        report.timings["encode+refine"] = time.perf_counter() - t
        t = time.perf_counter()
        shapes = list(P.numpy()) if follow is None else follow_fields(P, batch, follow, [g[4] for g in good])
        report.timings["follow"] = time.perf_counter() - t
        t = time.perf_counter()
        fitted = fit_outline_list([(shape, g[1]) for g, shape in zip(good, shapes)], settings)
        for (p, ch, stem, *_), params, outline in zip(good, P.numpy(), fitted):
            path = Path(output) / f"{stem}.svg"
            write_atomic(path, svg_document(outline))
            report.written.append(path)
            if ch is not None:
                glyphs[ch] = params
                outlines_by_char[ch] = outline
        report.timings["outline+write"] = time.perf_counter() - t
    report.glyphs = len(good)
    save_curves(Curves(glyphs, model.cfg.v, model.cfg.p), curves_path)
    report.written.append(curves_path)
    if font is not None:
        if outlines_by_char:
            write_outlines(outlines_by_char, font, Path(font).suffix.lower()[1:], family=family, style=style,
                           kern=kern, ufo_curves=ufo_curves, source={"images": len(good)})
            report.written.append(Path(font))
        else:
            report.failures.append(f"{font}: no image is named after a character (A.png, U+0041.png); "
                                   "no font written")
    return report


#: A recognised reference letter below this classifier probability is reported as uncertain.
LOW_CONFIDENCE = 0.5


#: Style refinement steps of ``style-transfer`` unless told otherwise: measured in BENCHMARKS.md on 30
#: val fonts, 20 steps gave SSIM A–Z 0.8535 against 0.8537 without and 80 steps 0.8478, for +0.3 s
#: and +0.4 s a font, so the default is none (the reference letters still follow their images).
DEFAULT_STYLE_REFINE_STEPS = 0


@dataclass(frozen=True)
class StyleTransferJob:
    refs: tuple  # reference image paths (one font)
    output: Path  # the font to write
    fmt: str = "ttf"  # ttf, otf, woff2 or ufo
    ufo_curves: str = "quadratic"  # a UFO's outlines: quadratic (the TTF's points) or cubic
    family: str = "Glyph2vec Transfer"
    style: str = "Regular"
    ref_char: str | None = None  # the letter of a single reference (else its file name's, else recognised)
    chars: str | None = None  # characters to generate (None: the model's set)
    refine_steps: int | None = None  # style refinement steps (None: DEFAULT_STYLE_REFINE_STEPS)
    svg_dir: Path | None = None
    curves: Path | None = None
    preview: Path | None = None
    checkpoint: Path | None = None
    settings: OutlineSettings = OutlineSettings()
    kern: bool = True  # a GPOS kern feature from the outlines
    force: bool = False


def run_style_transfer(job: StyleTransferJob, log=lambda m: None, warn=lambda m: None) -> JobReport:
    """The ``style-transfer`` job: references -> a whole font (and optional SVGs, curves, preview)."""
    from ..models import TRANSFER_KINDS, load_checkpoint

    t0 = time.perf_counter()
    report = JobReport()
    for out in [job.output, job.curves, job.preview]:
        if out is not None:
            check_writable(out, job.force)

    grays = [normalize.read_image(p) for p in job.refs]  # bad input fails before anything is loaded
    report.timings["read"] = time.perf_counter() - t0
    t = time.perf_counter()
    model, _ = load_checkpoint(job.checkpoint or default_transfer_checkpoint(), TRANSFER_KINDS)
    report.timings["load"] = time.perf_counter() - t
    chars = job.chars or model.cfg.chars
    if job.svg_dir is not None:  # every SVG's name is checked before anything is written
        refuse_existing([Path(job.svg_dir) / f"{svg_name(c)}.svg" for c in chars], job.force)
    t = time.perf_counter()
    if job.ref_char is not None and job.ref_char not in model.cfg.chars:
        raise InputError(f"--char {job.ref_char!r}: the model has no {job.ref_char!r} (it knows {model.cfg.chars})")
    given = [job.ref_char] if job.ref_char else [char_from_filename(p) for p in job.refs]
    given = [c if c is not None and c in model.cfg.chars else None for c in given]  # others: recognised
    images = normalize.normalise([(g, c, str(p)) for g, c, p in zip(grays, given, job.refs)])
    if any(c is None for c in given):  # recognise, then place again as that letter
        guesses = recognise(model, np.stack(images))
        for k, (c, r) in enumerate(zip(given, guesses)):
            if c is None:
                given[k] = r.char
                msg = f"{job.refs[k]}: read as {r.char!r} (p = {r.probability:.2f})"
                (warn if r.probability < LOW_CONFIDENCE else log)(
                    msg + ("; low confidence: name the letter with --char or the file name (A.png)"
                           if r.probability < LOW_CONFIDENCE else ""))
        images = normalize.normalise([(g, c, str(p)) for g, c, p in zip(grays, given, job.refs)])
    report.timings["normalise"] = time.perf_counter() - t
    steps = DEFAULT_STYLE_REFINE_STEPS if job.refine_steps is None else job.refine_steps
    params = transfer_params(model, np.stack(images), given, chars, steps, FOLLOW_REF_STEPS, report.timings)
    t = time.perf_counter()
    outs = fit_outlines(params, job.settings)
    report.timings["outline"] = time.perf_counter() - t
    t = time.perf_counter()
    write_outlines(outs, job.output, job.fmt, family=job.family, style=job.style, kern=job.kern,
                   ufo_curves=job.ufo_curves,
                   source={"checkpoint": job.checkpoint or "shipped transfer.pt",
                           "references": ", ".join(map(str, job.refs))})
    report.written.append(job.output)
    if job.svg_dir is not None:
        make_output_dir(job.svg_dir)
        for c, o in outs.items():  # (their names were checked before anything was written)
            path = Path(job.svg_dir) / f"{svg_name(c)}.svg"
            write_atomic(path, svg_document(o))
            report.written.append(path)
    if job.curves is not None:
        save_curves(Curves(params, model.cfg.recon.v, model.cfg.recon.p), job.curves)
        report.written.append(job.curves)
    report.timings["write"] = time.perf_counter() - t
    if job.preview is not None:
        from ..fonts.specimen import specimen_png

        t = time.perf_counter()
        if job.fmt == "ufo":  # the specimen is set from the binary font the UFO builds to
            import tempfile

            with tempfile.TemporaryDirectory() as d:
                write_font(outs, Path(d) / "preview.ttf", "ttf", family=job.family, style=job.style, kern=job.kern)
                specimen_png(Path(d) / "preview.ttf", job.preview)
        else:
            specimen_png(job.output, job.preview)
        report.written.append(job.preview)
        report.timings["preview"] = time.perf_counter() - t
    report.glyphs = len(outs)
    return report


def preprocess(paths: list[Path], output: Path, force: bool = False, fail_fast: bool = False) -> JobReport:
    """What the models see: each image normalised (one font: one scale) and written as a 64x64 PNG
    under the naming rule, plus ``contact.png`` (inputs' canvases side by side, 4x)."""
    from PIL import Image

    report = JobReport()
    plan, clashes = plan_names(paths)
    report.failures += clashes
    if fail_fast and clashes:
        raise InputError(clashes[0])
    refuse_existing([Path(output) / f"{stem}.png" for _, _, stem in plan] + [Path(output) / "contact.png"], force)
    make_output_dir(output)
    tiles = []
    for p, ch, stem, img, _ in read_font_images(plan, report, fail_fast):
        u8 = np.round(img * 255).astype(np.uint8)
        path = Path(output) / f"{stem}.png"
        write_atomic(path, _png_bytes(u8))
        report.written.append(path)
        tiles.append(u8)
    if tiles:
        big = [np.asarray(Image.fromarray(t).resize((256, 256), Image.NEAREST)) for t in tiles]
        per_row = 8
        rows = []
        for i in range(0, len(big), per_row):
            row = big[i:i + per_row]
            row += [np.full((256, 256), 255, np.uint8)] * (per_row - len(row))
            rows.append(np.hstack([np.pad(t, 2, constant_values=160) for t in row]))
        write_atomic(Path(output) / "contact.png", _png_bytes(np.vstack(rows)))
        report.written.append(Path(output) / "contact.png")
    report.glyphs = len(tiles)
    return report


def _png_bytes(a: np.ndarray) -> bytes:
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format="PNG")
    return buf.getvalue()


def interpolate(model, image_a: np.ndarray, image_b: np.ndarray, steps: int) -> torch.Tensor:
    """The linear walk between two glyph images' latents: curve parameters (steps, v, p, 6), ends included."""
    with torch.no_grad():
        z = model.encoder(torch.from_numpy(np.stack([image_a, image_b]))[:, None])  # (2, latent)
        t = torch.linspace(0, 1, steps)[:, None]  # (steps, 1)
        return model.decode((1 - t) * z[0] + t * z[1])  # (steps, v, p, 6)


def write_frames(P: torch.Tensor, strip: Path, size: int, svg_dir: Path | None = None, force: bool = False,
                 settings: OutlineSettings = OutlineSettings()) -> list[Path]:
    """Frames (steps, v, p, 6) -> a PNG strip of their renderings at ``size`` and, with ``svg_dir``, one
    SVG per frame (``frame00.svg`` ...) from the curves' outline; every name is checked before
    anything is written, every file written atomically."""
    from ..shapes.raster import render, to_uint8

    frames = [Path(svg_dir) / f"frame{i:02d}.svg" for i in range(len(P))] if svg_dir is not None else []
    check_writable(strip, force)
    refuse_existing(frames, force)
    write_atomic(strip, _png_bytes(to_uint8(np.hstack([render(P[i], size) for i in range(len(P))]))))
    written = [Path(strip)]
    if frames:
        make_output_dir(svg_dir)
        for path, o in zip(frames, fit_outline_list([(P[i].numpy(), None) for i in range(len(P))], settings)):
            write_atomic(path, svg_document(o))
            written.append(path)
    return written
