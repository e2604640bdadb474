"""The ``style-transfer`` job: one reference glyph (or a few of one font) -> a whole font in its style."""

from __future__ import annotations

import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError, plural
from ..files import (char_from_filename, check_output_dir, check_writable, glyph_file, refuse_existing, refuse_inputs_as_outputs, staged_folder,
                     write_atomic)
from ..fonts.build import write_font
from ..outlines.pipeline import fit_outlines
from ..outlines.policy import OutlineSettings, for_lines
from ..fonts.svg import svg_document
from ..fonts.write import write_outlines
from ..images import normalize
from ..interrupts import stops_deferred
from ..names import nearest_weight
from ..progress import SILENT, Prefixed, Progress
from ..images.drawing import Style, filled, line_units, read_drawing
from ..models.inference import (FOLLOW_REF_STEPS, LOW_CONFIDENCE, bank_fonts, default_transfer_checkpoint, leaned_on,
                                recognise, transfer_params)
from ..shapes.curves import Curves, save_curves
from .report import JobReport
from .transfer_job import StyleTransferJob


#: Style refinement steps of ``style-transfer`` unless told otherwise: measured in BENCHMARKS.md on 30
#: val fonts, 20 steps gave SSIM A–Z 0.8535 against 0.8537 without and 80 steps 0.8478, for +0.3 s
#: and +0.4 s a font, so the default is none (the reference letters still follow their images).
DEFAULT_STYLE_REFINE_STEPS = 0


def write_report_json(report: JobReport, path: Path) -> None:
    """``--json``: the report (files, timings, the training fonts leaned on), atomically."""
    import json

    write_atomic(path, json.dumps(report.as_dict(), indent=1) + "\n")


def family_targets(job: StyleTransferJob) -> dict:
    """What a family job writes into its folder: each weight's font (``Family-Light.ttf`` ...), or for a
    variable font its designspace, the variable TTF and (by weight) the UFO masters."""
    from ..names import postscript_name

    out = Path(job.output)
    if job.variable:
        return {"designspace": out / f"{postscript_name(job.family, 'Variable')}.designspace",
                "variable": out / f"{postscript_name(job.family, 'VF')}.ttf",
                **{w: out / f"{postscript_name(job.family, weight_style(w))}.ufo" for w in job.weights}}
    return {w: out / f"{postscript_name(job.family, weight_style(w))}.{job.fmt}" for w in job.weights}


def weight_style(weight: int) -> str:
    """The style name of a weight: 300 Light, 400 Regular, 700 Bold (the nearest hundred's name)."""
    from ..models.family import WEIGHT_NAMES

    return WEIGHT_NAMES[nearest_weight(weight)]


def run_style_transfer(job: StyleTransferJob, log=lambda m: None, warn=lambda m: None, workers=None,
                       progress: Progress = SILENT) -> JobReport:
    """The ``style-transfer`` job: references -> a whole font (and optional SVGs, curves, preview).
    ``workers``: outline workers started ahead (:class:`glyph2vec.outlines.fit.OutlineWorkers`);
    ``progress``: told each stage and the glyphs done (:class:`glyph2vec.progress.Progress`)."""
    t0 = time.perf_counter()
    report = JobReport()
    if job.weights:  # a family: a folder of fonts, checked before any work
        check_output_dir(job.output)
        refuse_existing(list(family_targets(job).values()), job.force)
    refuse_inputs_as_outputs([job.output, job.svg_dir, job.curves, job.preview, job.report_json], job.refs)
    for out in [None if job.weights else job.output, job.curves, job.preview, job.report_json]:
        if out is not None:
            check_writable(out, job.force)

    progress.stage(f"reading {plural(len(job.refs), 'reference')}")
    grays = [normalize.read_image(p) for p in job.refs]  # bad input fails before anything is loaded
    report.timings["read"] = time.perf_counter() - t0
    t = time.perf_counter()
    progress.stage("loading the model")
    model = transfer_model(job.checkpoint)
    report.timings["load"] = time.perf_counter() - t
    chars = job.chars or model.cfg.chars
    if job.svg_dir is not None:  # every SVG's name is checked before anything is written
        check_output_dir(job.svg_dir)
        refuse_existing([glyph_file(job.svg_dir, c, ".svg") for c in chars], job.force)
    t = time.perf_counter()
    if job.ref_char is not None and job.ref_char not in model.cfg.chars:
        raise InputError(f"--char {job.ref_char!r}: the model has no {job.ref_char!r} (it knows {model.cfg.chars})")
    images, given = read_references(model, grays, job.refs, job.ref_char, log, warn, report.readings)
    line, drawings = (None, None) if job.as_solid else _outline_line(grays, given, job.refs, log)
    if line is not None:  # an outline face: the model is shown the letters its lines go round
        images = _place_references([filled(g, d) for g, d in zip(grays, drawings)], given, job.refs)
    report.timings["normalise"] = time.perf_counter() - t
    fines = fine_references(grays, given, job.refs) if line is None else None  # the references' corners read on them
    if job.weights:
        if line is not None:
            raise InputError(f"{job.refs[0]}: --weights makes solid faces; give a solid reference, or --as-solid")
        report = _write_family(job, model, np.stack(images), given, chars, report, log, workers, fines, progress)
        if job.report_json is not None:
            write_report_json(report, job.report_json)
        return report
    steps = DEFAULT_STYLE_REFINE_STEPS if job.refine_steps is None else job.refine_steps
    extra = _unasked(chars, given) if line is None else ""
    progress.stage(f"the model draws {plural(len(chars), 'glyph')}")
    params = transfer_params(model, np.stack(images), given, chars + extra, steps, FOLLOW_REF_STEPS, report.timings)
    read_only = {c: params.pop(c) for c in extra}  # reference letters not asked for: their corners are read only
    report.leans_on = leaned_on(model, np.stack(images), given, bank_fonts(job.checkpoint))
    t = time.perf_counter()
    if line is None:
        outs = fit_outlines(params, job.settings, workers=workers, progress=progress)
        read = {**outs, **(fit_outlines(read_only, job.settings) if read_only else {})}
        progress.stage("corners")
        outs = _cornered(outs, _corner_style(job, read, images, given, log, fines))
    else:  # each glyph drawn back as its contour, a line as wide as the references'
        from ..outlines.mend import whole_curve_ramp
        from ..shapes.convention import DEFAULT
        from ..shapes.raster import contour_ramp

        s = DEFAULT.units_per_field
        cleaned = job.settings.resolved(from_curves=True)  # the seams the outline would close, closed first
        drawn = {c: contour_ramp(P, job.settings.pitch, line / s, cleaned.clean_radius / s,
                                 cleaned.spur_radius / s, (cleaned.hole_area or cleaned.speck_area) / s ** 2,
                                 LINE_SMOOTH * cleaned.smooth / s, ramp=whole_curve_ramp(P, c, job.settings))
                 for c, P in params.items()}  # each solid letter made whole before it is drawn as its contour
        outs = fit_outlines(drawn, for_lines(job.settings, line), workers=workers, progress=progress)
    report.timings["outline"] = time.perf_counter() - t
    report.glyphs = len(outs)
    progress.stage(f"writing {Path(job.output).name}")
    with stops_deferred():  # the font and its SVGs, curves, preview and report are written together
        _write_outputs(job, outs, params, model, report)
    return report


def _write_outputs(job: StyleTransferJob, outs: dict, params: dict, model, report: JobReport) -> None:
    """One font's outputs (their names checked before any work): the font, then the SVGs, the curves, the
    preview and the JSON report."""
    t = time.perf_counter()
    write_outlines(outs, job.output, job.fmt, family=job.family, style=job.style, kern=job.kern,
                   ufo_curves=job.ufo_curves, hint=job.hint, unicase=job.unicase,
                   source={"checkpoint": job.checkpoint or "shipped transfer.pt",
                           "references": ", ".join(map(str, job.refs))})
    report.written.append(job.output)
    if job.svg_dir is not None:
        with staged_folder(job.svg_dir) as stage:  # (their names were checked before anything was written)
            for c, o in outs.items():
                write_atomic(glyph_file(stage, c, ".svg"), svg_document(o))
        report.written += [glyph_file(job.svg_dir, c, ".svg") for c in outs]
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
                write_font(outs, Path(d) / "preview.ttf", "ttf", family=job.family, style=job.style, kern=job.kern,
                           unicase=job.unicase)
                specimen_png(Path(d) / "preview.ttf", job.preview)
        else:
            specimen_png(job.output, job.preview)
        report.written.append(job.preview)
        report.timings["preview"] = time.perf_counter() - t
    if job.report_json is not None:
        write_report_json(report, job.report_json)


def _write_family(job: StyleTransferJob, model, refs: np.ndarray, given: list, chars: str, report: JobReport, log,
                  workers, fines: list, progress: Progress = SILENT) -> JobReport:
    """A family of one font a weight (:func:`glyph2vec.models.inference.family_params`), written together
    into the folder ``job.output`` (all of them, or none)."""
    from ..models.family import WEIGHT_NAMES
    from ..models.inference import family_params

    t = time.perf_counter()
    weights, rows = list(job.weights), bank_fonts(job.checkpoint)
    # a variable font's default master is the reference's own weight, which must lie inside the asked range
    extra = _unasked(chars, given)
    progress.stage(f"the model draws {plural(len(chars), 'glyph')} in {len(weights)} weights")
    own, by_weight = family_params(model, refs, given, chars + extra, weights, rows, report.timings,
                                   with_own=job.variable)
    nearest = min(by_weight, key=lambda w: abs(w - own))  # the references' corners are read on this weight
    read_only = {c: by_weight[nearest][c] for c in extra}
    by_weight = {w: {c: P for c, P in params.items() if c not in extra} for w, params in by_weight.items()}
    read_only = fit_outlines(read_only, job.settings) if read_only else {}
    if job.variable and not min(weights) <= own <= max(weights):
        raise InputError(f"--weights {','.join(map(str, weights))}: the range does not hold the reference's weight "
                         f"({own}, {WEIGHT_NAMES[own]}), a variable font's default master")
    report.timings["family"] = time.perf_counter() - t
    report.notes.append(f"the reference's weight: {own} ({WEIGHT_NAMES[own]}), read from the training fonts "
                        "nearest it; the other weights move as their families do")
    log(report.notes[-1])
    report.leans_on = leaned_on(model, refs, given, rows)
    t = time.perf_counter()
    outs = {w: fit_outlines(params, job.settings, workers=workers,
                            progress=Prefixed(progress, f"weight {w} ({weight_style(w)}): "))
            for w, params in by_weight.items()}
    progress.stage("corners")
    # every weight drawn with the references' corners, read on the weight nearest theirs (a variable font's
    # masters without a pixel grid: their points must match)
    style = _corner_style(job, {**outs[nearest], **read_only}, refs, given, log, fines, pixels=not job.variable)
    outs = {w: _cornered(o, style) for w, o in outs.items()}
    if job.variable:
        return _write_variable(job, own, outs, report, workers, t, progress)
    targets = family_targets(job)
    progress.stage(f"writing {len(outs)} fonts")
    report.timings["outline"] = time.perf_counter() - t
    t = time.perf_counter()
    with staged_folder(job.output) as stage:
        for w, o in outs.items():
            write_outlines(o, stage / targets[w].name, job.fmt, family=job.family, style=weight_style(w), kern=job.kern,
                           ufo_curves=job.ufo_curves, hint=job.hint, unicase=job.unicase,
                           source={"checkpoint": job.checkpoint or "shipped transfer.pt",
                                   "references": ", ".join(map(str, job.refs)), "weight": w,
                                   "reference weight": own})
    report.written += list(targets.values())
    report.timings["write"] = time.perf_counter() - t
    report.glyphs = sum(len(o) for o in outs.values())
    return report


def _write_variable(job: StyleTransferJob, own: int, fitted: dict, report: JobReport, workers,
                    started: float, progress: Progress = SILENT) -> JobReport:
    """A variable font of a family: every weight fitted as its static font is (``fitted``: {weight: outlines},
    their fit ``started`` at that time), then the reference's weight's points moved onto each other weight's
    outlines (:mod:`glyph2vec.outlines.masters`), written as UFO masters, a designspace and the variable TTF,
    together into the folder ``job.output``."""
    from ..outlines.masters import compatible, master_outlines, matched
    from ..fonts.variable import write_variable
    from ..names import postscript_name

    t = started
    default = fitted[own]
    progress.stage(f"masters on the {own} ({weight_style(own)}) outlines", len(fitted))
    masters = {}
    for w, o in fitted.items():
        masters[w] = default if w == own else master_outlines(default, o, workers)
        progress.advance()
    masters, kept = matched(masters, own)  # a glyph whose points could not all be moved keeps its own outline
    if kept:
        report.warnings.append(f"{', '.join(map(repr, kept[:5]))}: its masters could not be matched point for point; "
                               f"it keeps the {own} ({weight_style(own)}) outline at every weight of the variable font")
    bad = compatible(list(masters.values()))
    if bad:  # one outline in every master: this would be a bug, not the user's input
        raise InputError(f"the masters of {', '.join(bad[:5])} are not point-compatible; no font written")
    report.timings["outline"] = time.perf_counter() - t
    t = time.perf_counter()
    refuse_existing([Path(job.output) / f"{postscript_name(job.family, weight_style(w))}.ufo" for w in masters],
                    job.force)  # the reference's own master too, which no --weights named
    progress.stage("writing the variable font and its masters")
    with staged_folder(job.output) as stage:
        written = write_variable(masters, own, stage, job.family, weight_style, kern=job.kern)
    report.written += [Path(job.output) / written["variable"].name, Path(job.output) / written["designspace"].name]
    report.written += [Path(job.output) / p.name for p in written["masters"]]
    report.timings["write"] = time.perf_counter() - t
    report.glyphs = len(default)
    return report


def _corner_style(job: StyleTransferJob, read: dict, images, given: list, log, fines: list | None = None,
                  pixels: bool = True):
    """How the font's corners are drawn (:class:`glyph2vec.outlines.corners.CornerStyle`): rounded to
    ``job.corner_radius`` when given, else as the references have them (:func:`glyph2vec.outlines.corners.
    reference_style`: ``read``, the outlines of the weight they were drawn at, against their canvases
    ``images`` and, where the sources have the pixels, their finer canvases ``fines``); ``pixels`` False: no
    pixel grid (a variable font's masters, whose points must match)."""
    from dataclasses import replace

    from ..outlines.corners import CornerStyle, reference_style

    if job.corner_radius is not None:
        return CornerStyle(radius=job.corner_radius)
    style = reference_style([read[c] for c in given], list(images), list(given), fines)
    if style.grid is not None and not pixels:
        log("the references are a pixel face's: a variable font's masters are drawn smooth (write static weights "
            "for pixels)")
        style = replace(style, grid=None)
    if style.describe():
        log(f"the references' corners: {style.describe()}")
    return style


def _cornered(outs: dict, style) -> dict:
    """A font's outlines with the corners of ``style`` (:class:`glyph2vec.outlines.corners.CornerStyle`)."""
    return {c: style(o) for c, o in outs.items()} if style.describe() else outs


#: A reference's fine canvas (its corners read on it) is at most this many times the canvas's side.
FINE_DETAIL = 4


def fine_references(grays: list, chars: list, paths) -> list:
    """Each reference on a canvas as many times finer as its source has pixels for (at most FINE_DETAIL;
    None for a source no larger than the canvas), placed as on the canvas
    (:func:`glyph2vec.images.normalize.normalise_fine`)."""
    out = []
    for g, c, p in zip(grays, chars, paths):
        got = normalize.normalise_fine([(g, c, str(p))], most_detail=FINE_DETAIL)[0]
        out.append(None if isinstance(got, Exception) else got[1])
    return out


def _unasked(chars: str, given: list) -> str:
    """The reference letters that ``chars`` does not ask for (generated too, to read their corners on)."""
    return "".join(c for c in dict.fromkeys(given) if c not in chars)


@lru_cache(maxsize=1)
def transfer_model(checkpoint: Path | None = None):
    """A transfer checkpoint's model (default: the shipped one), loaded once a process."""
    from ..models.checkpoint import load_checkpoint
    from ..models.inference import TRANSFER_KINDS

    return load_checkpoint(checkpoint or default_transfer_checkpoint(), TRANSFER_KINDS)[0]


#: An outline face's line follows its solid letter's edge smoothed over this share of the curves' smoothing
#: (the line's own fit is too fine to smooth it: outlines.policy.for_lines).
LINE_SMOOTH = 0.5


def _outline_line(grays: list, chars: list, paths, log) -> tuple:
    """How the references are drawn (:func:`glyph2vec.images.drawing.read_drawing`): (the line width in
    font units, or None when they are solid; each reference's drawing); an inline or stencil letter, or
    outline and solid letters mixed, is refused in one line naming the reference."""
    drawings = [read_drawing(g, c) for g, c in zip(grays, chars)]
    for d, p in zip(drawings, paths):
        if d.maybe_small_outline:
            raise InputError(f"{p}: {d.describe()}, or --as-solid to take it as it is")
        if d.style in (Style.INLINE, Style.STENCIL):
            raise InputError(f"{p}: {d.describe()}; glyph2vec writes solid and outline faces only: give a letter "
                             "of the face drawn solid, or --as-solid to take it as it is")
    outline = [d.style is Style.OUTLINE for d in drawings]
    if not any(outline):
        return None, drawings
    if not all(outline):
        solid = paths[outline.index(False)]
        raise InputError(f"{solid}: a solid letter among outline (hollow) references ({paths[outline.index(True)]}); "
                         "give references of one style")
    width = float(np.median([line_units(d, c) for d, c in zip(drawings, chars)]))
    for d, p in zip(drawings, paths):
        log(f"{p}: {d.describe()}: the font is drawn as outlines {width:.0f} units wide")
    return width, drawings


def read_references(model, grays: list, paths, ref_char: str | None = None, log=lambda m: None,
                    warn=lambda m: None, readings: list | None = None) -> tuple[list, list]:
    """References of one font -> (each placed on the canvas, its letter): the letter from ``ref_char``
    or its file name, else read by the model's classifier (said, and warned when unsure; each reading
    also added to ``readings``)."""
    given = [ref_char] if ref_char else [char_from_filename(p) for p in paths]
    given = [c if c is not None and c in model.cfg.chars else None for c in given]  # others: recognised
    images = _place_references(grays, given, paths)
    if any(c is None for c in given):  # recognise, then place again as that letter
        guesses = recognise(model, np.stack(images))
        for k, (c, r) in enumerate(zip(given, guesses)):
            if c is None:
                given[k] = r.char
                msg = f"{paths[k]}: read as {r.char!r} (p = {r.probability:.2f})"
                if readings is not None:
                    readings.append(msg + ("; unsure" if r.probability < LOW_CONFIDENCE else ""))
                (warn if r.probability < LOW_CONFIDENCE else log)(
                    msg + ("; low confidence: name the letter with --char or the file name (A.png)"
                           if r.probability < LOW_CONFIDENCE else ""))
        images = _place_references(grays, given, paths)
    return images, given


#: A variable font between two references: its axis (a custom one: tag in capitals), from 0 (the first
#: reference's font, the default) to 100 (the second's).
BLEND_AXIS = ("BLND", "Blend", 0, 100)


def run_style_blend(refs: tuple, output: Path, steps: int, settings: OutlineSettings = OutlineSettings(),
                    family: str = "Glyph2vec Blend", checkpoint: Path | None = None, force: bool = False,
                    log=lambda m: None, workers=None) -> JobReport:
    """``interpolate A.png B.png --variable``: each reference's whole font (as ``style-transfer`` makes it),
    the first's points moved onto the second's outlines, as one variable TTF with the axis BLEND_AXIS and
    ``steps`` named instances along it."""
    import tempfile

    from ..outlines.masters import compatible, master_outlines
    from ..fonts.variable import write_variable

    report = JobReport()
    check_writable(output, force)
    grays = [normalize.read_image(p) for p in refs]
    model = transfer_model(checkpoint)
    params = []
    for g, p in zip(grays, refs):
        images, given = read_references(model, [g], [p], None, log, log)
        params.append(transfer_params(model, np.stack(images), given, model.cfg.chars, 0, FOLLOW_REF_STEPS,
                                      report.timings))
    default = fit_outlines(params[0], settings, workers=workers)
    other = master_outlines(default, fit_outlines(params[1], settings, workers=workers), workers)
    bad = compatible([default, other])
    if bad:
        raise InputError(f"the masters of {', '.join(bad[:5])} are not point-compatible; no font written")
    tag, name, lo, hi = BLEND_AXIS
    with tempfile.TemporaryDirectory(dir=Path(output).parent) as d:
        built = write_variable({lo: default, hi: other}, lo, Path(d), family, lambda v: f"Blend {v:g}",
                               axis=(tag, name), instances=[lo + (hi - lo) * k / (steps - 1) for k in range(steps)])
        write_atomic(output, Path(built["variable"]).read_bytes())
    report.written.append(Path(output))
    report.glyphs = len(default)
    return report


def _place_references(grays: list, chars: list, paths) -> list:
    """Each reference placed on the canvas by its own letter's known height: references are crops (of a
    specimen, a scan) that share no scale, so one drawn 64 px high and one 300 px high both land at the
    convention's size for their letters (:func:`glyph2vec.images.normalize.normalise`, one at a time)."""
    return [normalize.normalise([(g, c, str(p))])[0] for g, c, p in zip(grays, chars, paths)]
