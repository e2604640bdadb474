"""The ``export`` job: a curves file or outlines -> a font (by the output's suffix) or one SVG per glyph."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..files import check_output_dir, check_writable, glyph_file, refuse_existing, staged_folder, write_atomic
from ..fonts.build import FIXED_TIMESTAMP
from ..outlines.outline import GlyphOutline
from ..outlines.pipeline import fit_outlines
from ..outlines.policy import OutlineSettings
from ..fonts.svg import svg_document
from ..fonts.write import WRITE_SUFFIXES, write_outlines
from ..shapes.curves import Curves


def check_export_output(output: Path, keys, force: bool) -> None:
    """Where an export writes, checked before any work: a font (by suffix: .ttf .otf .woff2 .ufo) that may be
    written (:func:`glyph2vec.files.check_writable`), or a folder whose SVGs (one a glyph key) are not there
    already (unless ``force``); files of other names in the folder are kept."""
    output = Path(output)
    suffix = output.suffix.lower()
    if suffix in WRITE_SUFFIXES:
        check_writable(output, force)
    elif suffix:
        raise InputError(f"{output}: unknown output type {suffix!r} (use .ttf, .otf, .woff2, .ufo or a directory)")
    else:
        check_output_dir(output)
        refuse_existing([glyph_file(output, k, ".svg") for k in keys], force)


def export(curves: Curves, output: Path, family: str = "Glyph2vec", style: str = "Regular",
           settings: OutlineSettings = OutlineSettings(), timestamp: int | None = FIXED_TIMESTAMP,
           kern: bool = True, ufo_curves: str = "quadratic", hint: bool = True, unicase: bool = True,
           force: bool = False) -> list[Path]:
    """Write a font (by suffix: .ttf .otf .woff2 .ufo) or, for a directory, one SVG per glyph; nothing
    there is written over without ``force`` (checked before the outlines are fitted)."""
    check_export_output(output, curves.glyphs, force)
    return export_outlines(fit_outlines(curves.glyphs, settings), output, family=family, style=style, timestamp=timestamp,
                           kern=kern, ufo_curves=ufo_curves, hint=hint, unicase=unicase, force=force)


def export_outlines(outs: dict[str, GlyphOutline], output: Path, family: str = "Glyph2vec", style: str = "Regular",
                    timestamp: int | None = FIXED_TIMESTAMP, kern: bool = True, pairs: dict | None = None,
                    ufo_curves: str = "quadratic", source: dict | None = None, hint: bool = True,
                    unicase: bool = True, force: bool = False) -> list[Path]:
    """Outlines -> a font (by suffix) or one SVG per glyph into a directory; ``pairs``: the kerning to
    write instead of the outlines' own (a UFO's); nothing written over without ``force``."""
    output = Path(output)
    check_export_output(output, outs, force)
    suffix = output.suffix.lower()
    if suffix in WRITE_SUFFIXES:
        write_outlines(outs, output, suffix[1:], family=family, style=style, timestamp=timestamp, kern=kern,
                       pairs=pairs, ufo_curves=ufo_curves, source=source, hint=hint, unicase=unicase)
        return [output]
    names = {ch: glyph_file(output, ch, ".svg").name for ch in outs}  # every name checked before any is written
    with staged_folder(output) as stage:
        for ch, o in outs.items():
            write_atomic(stage / names[ch], svg_document(o))
    return [output / names[ch] for ch in outs]
