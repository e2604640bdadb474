"""The ``vectorize`` and ``preprocess`` jobs: glyph images (a folder, files, or one sheet of letters) of
one font -> one SVG each, ``curves.json`` and optionally a font; or the 64x64 canvases the model sees."""

from __future__ import annotations

import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..progress import SILENT, Progress
from ..errors import InputError, plural
from ..files import (check_output_dir, check_writable, file_stem, key_stem, plan_names, png_bytes, refuse_existing,
                     safe_stem, staged_folder, write_atomic)
from ..outlines.pipeline import fit_outline_list
from ..outlines.policy import OutlineSettings
from ..fonts.svg import svg_document
from ..fonts.write import WRITE_SUFFIXES, write_outlines
from ..images import normalize
from ..images.follow import FollowSettings, follow_fields
from ..charsets import key_char, parse_entries, sample_keys
from ..images.sheet import sheet_of
from ..models.inference import LOW_CONFIDENCE, encode, recognise, refine
from ..shapes.curves import Curves, save_curves
from .report import JobReport
from .vectorize_job import VectorizeJob

#: The curves file a vectorize folder holds beside its SVGs.
CURVES_FILE = "curves.json"
#: preprocess's contact sheet of the canvases.
CONTACT_FILE = "contact.png"


def classifier_for(paths: list[Path], sheet_chars: str | None = None):
    """The shipped character classifier when some input may need its letter read (an image whose name
    names none, a sheet among them, without ``--chars``), else None (nothing loaded)."""
    from ..files import char_from_filename

    if sheet_chars is None and any(char_from_filename(p) is None for p in paths):
        return _shipped_classifier()
    return None


@lru_cache(maxsize=1)
def _shipped_classifier():
    """The shipped transfer model (its classifier reads letters), loaded once a process."""
    from ..models.inference import load_transfer_model

    return load_transfer_model()


@lru_cache(maxsize=1)
def recon_model(checkpoint: Path | None = None):
    """A reconstruction checkpoint's model (default: the shipped one), loaded once a process."""
    from ..models.checkpoint import load_checkpoint
    from ..models.inference import default_checkpoint
    from ..models.recon import ReconModel

    return load_checkpoint(checkpoint or default_checkpoint(), ReconModel)[0]


def accept_readings(guesses: list, where: list[str], taken: set, noun: str, hint, notes: list,
                    confident_notes: bool = True, readings: list | None = None) -> list[str | None]:
    """The classifier's readings of images, most confident first: an uncertain one (under
    LOW_CONFIDENCE) or one of a letter already ``taken`` is noted and left out (None); ``where`` names
    each image in the notes, ``hint(char)`` says how to name it instead; every reading is also added
    to ``readings`` (``where: read as 'O' (p = 0.85)``, ``; unsure`` or ``; left out`` after it)."""
    out = [None] * len(guesses)
    for k in sorted(range(len(guesses)), key=lambda k: -guesses[k].probability):
        r = guesses[k]
        if readings is not None:
            fate = "; unsure, left out" if r.probability < LOW_CONFIDENCE else (
                "; another's letter, left out" if r.char in taken else "")
            readings.append(f"{where[k]}: read as {r.char!r} (p = {r.probability:.2f}){fate}")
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
                                   "input", lambda c: f"name the file, e.g. {file_stem(c)}.png", report.notes,
                                   readings=report.readings)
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


def read_sheet(path: Path, chars: str | None, report: JobReport, recogniser=None, most_detail: int = 1,
               page=None):
    """One page of letters (``page``: already split, else split here) -> (the split
    :class:`~glyph2vec.images.sheet.Sheet`, its labels, and the good glyphs as :func:`read_font_images`
    gives them: [(path, char, stem, canvas, fine)]).

    ``chars``: the letters in reading order (:func:`glyph2vec.charsets.parse_entries`: a letter named
    twice is a second sample, an alternate; ``{fi}`` or ``f_i`` a ligature); the count must match. Without it
    each glyph is read by ``recogniser``; an uncertain or repeated reading is reported and its glyph
    kept out of the font (its SVG is named by its place, row and column)."""
    from ..images import sheet as sh

    name = str(path)
    page = page if page is not None else sh.split_sheet(normalize.read_image(path), name)
    if chars is not None:
        entries = parse_entries(chars)
        sh.check_count(page, entries, name)
        given = sample_keys(entries)
    else:
        if recogniser is None:
            raise InputError(f"{name}: {plural(len(page.glyphs), 'glyph')} on the page; name them in reading order "
                             "with --chars (the classifier is off)")
        unknown = [c for c, _ in sh.place_glyphs(page, [None] * len(page.glyphs))]
        guesses = recognise(recogniser, np.stack(unknown))
        where = [f"{name}: row {g.row + 1}, glyph {_column(page, k) + 1}" for k, g in enumerate(page.glyphs)]
        before = len(report.notes)
        given = accept_readings(guesses, where, set(), "glyph", lambda c: "name the letters with --chars",
                                report.notes, confident_notes=False)
        report.notes.append(f"{name}: read {sum(c is not None for c in given)} of {len(page.glyphs)} glyphs "
                            "by the classifier")
        report.readings += report.notes[-1:] + report.notes[before:-1]  # a sheet's: the count, and those left out
    placed = sh.place_glyphs(page, [key_char(c) if c is not None else None for c in given], most_detail=most_detail)
    stem = safe_stem(Path(path).stem)
    good, labels = [], []
    for k, (c, (canvas, fine)) in enumerate(zip(given, placed)):
        g = page.glyphs[k]
        out_stem = key_stem(c) if c is not None else f"{stem}-row{g.row + 1}-{_column(page, k) + 1:02d}"
        good.append((Path(path), c, out_stem, canvas, fine))
        labels.append(c.replace(" ", ".") if c is not None else "?")
    return page, labels, good


def read_template(pages: list, report: JobReport, most_detail: int = 1) -> list:
    """Read template pages (:func:`glyph2vec.images.scan.template_pages`) -> the good glyphs as
    :func:`read_font_images` gives them, [(path, glyph key, stem, canvas, fine)], every cell placed by
    its printed baseline and cap height; empty cells, ink over a border and missing pages go to
    ``report.notes``."""
    from ..images.scan import missing_pages, page_notes, placed

    good = []
    for rp in pages:
        report.notes += page_notes(rp)
        for cell, canvas, fine in placed(rp, most_detail):
            good.append((Path(rp.name), cell.key, key_stem(cell.key), canvas, fine))
    gone = missing_pages(pages)
    if gone:
        report.notes.append(f"warning: {plural(len(gone), 'page')} of the template not given: "
                            f"{', '.join(map(str, gone))} (their characters are left out)")
    return good


def _column(page, k: int) -> int:
    """The place of glyph k within its row (0: leftmost)."""
    row = page.glyphs[k].row
    return sum(1 for g in page.glyphs[:k] if g.row == row)


def vectorize(model, paths: list[Path], output: Path, font: Path | None = None, refine_steps: int = 0,
              settings: OutlineSettings = OutlineSettings(), force: bool = False, fail_fast: bool = False,
              family: str = "Glyph2vec", style: str = "Regular", kern: bool = True, recogniser=None,
              follow: FollowSettings | None = FollowSettings(),
              ufo_curves: str = "quadratic", sheet_chars: str | None = None,
              preview: Path | None = None, workers=None, page=None, hint: bool = True,
              template: bool = False, unicase: bool = True, progress: Progress = SILENT) -> JobReport:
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
    existing is overwritten without ``force``; every file is written atomically. Images that are the pages
    of a filled template (:mod:`glyph2vec.images.template`; found by their corner marks, or ``template``:
    taken as such, and refused when they are not) give their cells' glyphs, a letter's second sample an
    alternate, a ligature's cell its ligature (:func:`read_template`). ``workers``: outline workers
    started ahead (:class:`glyph2vec.outlines.fit.OutlineWorkers`); ``page``: the one image already
    split (:func:`glyph2vec.images.sheet.sheet_of`); ``progress``: told each stage and the glyphs done."""
    t0 = time.perf_counter()
    progress.stage(f"reading {plural(len(paths), 'image')}")
    report = JobReport()
    pages = None
    if page is None and sheet_chars is None:
        from ..images.scan import template_pages

        pages = template_pages(paths, template)
    elif template:
        raise InputError("--template reads a filled template, which names its own characters; leave out --chars")
    if pages is None and page is None and sheet_chars is None and len(paths) == 1:
        page = sheet_of(paths[0])
    sheet_mode = pages is None and (sheet_chars is not None or page is not None)
    if sheet_mode and len(paths) != 1:
        raise InputError(f"--chars names the letters of one sheet; {plural(len(paths), 'image')} were given")
    if preview is not None and not sheet_mode:
        raise InputError(f"{preview}: --preview shows how a sheet was split; give one image of several glyphs")
    for out in [font, preview]:
        if out is not None:
            check_writable(out, force)
    if font is not None and Path(font).suffix.lower() not in WRITE_SUFFIXES:
        raise InputError(f"{font}: unknown font type {Path(font).suffix!r} (use .ttf, .otf, .woff2 or .ufo)")
    output = Path(output)
    check_output_dir(output)
    most_detail = follow.most_detail if follow is not None else 1
    shrunk = []  # a template's glyphs (in read_template's order): how much smaller than written the canvas holds each
    if pages is not None:
        from ..images.scan import shrinks

        good = read_template(pages, report, most_detail)
        shrunk = [k for rp in pages for k in shrinks(rp)]
        refuse_existing([output / CURVES_FILE] + [output / f"{g[2]}.svg" for g in good], force)
    elif sheet_mode:
        page, labels, good = read_sheet(paths[0], sheet_chars, report, recogniser, most_detail, page)
        refuse_existing([output / CURVES_FILE] + [output / f"{g[2]}.svg" for g in good], force)
    else:
        plan, clashes = plan_names(paths)
        report.failures += clashes
        if fail_fast and clashes:
            raise InputError(clashes[0])
        refuse_existing([output / CURVES_FILE] + [output / f"{stem}.svg" for _, _, stem in plan], force)
        good = read_font_images(plan, report, fail_fast, recogniser, most_detail)
    report.timings["read"] = time.perf_counter() - t0
    if not good:  # nothing to write: no folder, no font (the failures say why)
        return report
    t = time.perf_counter()
    progress.stage(f"the model reads {plural(len(good), 'glyph')}")
    batch = np.stack([g[3] for g in good])
    P = refine(model, encode(model, batch), batch, refine_steps)
    report.timings["encode+refine"] = time.perf_counter() - t
    t = time.perf_counter()
    if follow is not None:
        progress.stage(f"following the edges of {plural(len(good), 'glyph')}")
    shapes = list(P.numpy()) if follow is None else follow_fields(P, batch, follow, [g[4] for g in good])
    report.timings["follow"] = time.perf_counter() - t
    t = time.perf_counter()
    fitted = fit_outline_list([(shape, key_char(g[1]) if g[1] else None) for g, shape in zip(good, shapes)], settings,
                              workers=workers, progress=progress)  # an alternate fitted and tidied as its letter
    if shrunk:  # ink the canvas could not hold at its written size (a long descender) brought back to it
        fitted = [o.scaled(1.0 / k) if k < 1.0 else o for o, k in zip(fitted, shrunk)]
    report.timings["outline"] = time.perf_counter() - t
    t = time.perf_counter()
    glyphs = {ch: params for (_, ch, *_), params in zip(good, P.detach().numpy()) if ch is not None}
    outlines_by_char = {g[1]: outline for g, outline in zip(good, fitted) if g[1] is not None}
    report.glyphs = len(good)
    progress.stage("writing")
    if preview is not None:
        from ..images.sheet import preview_png

        preview_png(page, labels, preview)
        report.written.append(Path(preview))
    with staged_folder(output) as stage:  # the folder's files appear together (with the font), or not at all
        for (_, _, stem, *_), outline in zip(good, fitted):
            write_atomic(stage / f"{stem}.svg", svg_document(outline))
        save_curves(Curves(glyphs, model.cfg.v, model.cfg.p), stage / CURVES_FILE)
        if font is not None:
            if outlines_by_char:
                write_outlines(outlines_by_char, font, Path(font).suffix.lower()[1:], family=family, style=style,
                               kern=kern, ufo_curves=ufo_curves, source={"images": len(good)}, hint=hint,
                               unicase=unicase)
                report.written.append(Path(font))
            else:
                report.failures.append(f"{font}: no image is named after a character (A.png, U+0041.png); "
                                       "no font written")
    report.written += [output / f"{g[2]}.svg" for g in good] + [output / CURVES_FILE]
    report.timings["write"] = time.perf_counter() - t
    return report


def vectorize_job(job: VectorizeJob, paths: list[Path], workers=None, page=None, fail_fast: bool = False,
                  progress: Progress = SILENT) -> JobReport:
    """A :class:`VectorizeJob`'s font (one run's, or a batch's font with its fields replaced): its model and
    classifier, loaded once a process, and :func:`vectorize`."""
    recogniser = classifier_for(paths, job.sheet_chars) if job.recognise else None
    return vectorize(recon_model(job.checkpoint), paths, job.output, job.font, force=job.force, fail_fast=fail_fast,
                     family=job.family, recogniser=recogniser, sheet_chars=job.sheet_chars, preview=job.preview,
                     workers=workers, page=page, template=job.template, progress=progress, **job.vectorize_options())


def preprocess(paths: list[Path], output: Path, force: bool = False, fail_fast: bool = False) -> JobReport:
    """What the models see: each image normalised (one font: one scale) and written as a 64x64 PNG
    under the naming rule, plus ``contact.png`` (inputs' canvases side by side, 4x)."""
    from PIL import Image

    report = JobReport()
    plan, clashes = plan_names(paths)
    report.failures += clashes
    if fail_fast and clashes:
        raise InputError(clashes[0])
    output = Path(output)
    check_output_dir(output)
    refuse_existing([output / f"{stem}.png" for _, _, stem in plan] + [output / CONTACT_FILE], force)
    good = read_font_images(plan, report, fail_fast)
    if not good:
        return report
    tiles = [np.round(img * 255).astype(np.uint8) for _, _, _, img, _ in good]
    big = [np.asarray(Image.fromarray(t).resize((256, 256), Image.NEAREST)) for t in tiles]
    per_row = 8
    rows = []
    for i in range(0, len(big), per_row):
        row = big[i:i + per_row]
        row += [np.full((256, 256), 255, np.uint8)] * (per_row - len(row))
        rows.append(np.hstack([np.pad(t, 2, constant_values=160) for t in row]))
    with staged_folder(output) as stage:
        for (_, _, stem, _, _), u8 in zip(good, tiles):
            write_atomic(stage / f"{stem}.png", png_bytes(u8))
        write_atomic(stage / CONTACT_FILE, png_bytes(np.vstack(rows)))
    report.written += [output / f"{g[2]}.png" for g in good] + [output / CONTACT_FILE]
    report.glyphs = len(tiles)
    return report
