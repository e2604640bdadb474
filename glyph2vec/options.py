"""The command line's options, each defined once (as pip-tools does), with their defaults taken from the
job and configuration dataclasses (one place), and the parameter types that turn a value into what a job
takes (a usage error, exit 2, when it cannot). Importing it imports click and torch-free modules only.
"""

from __future__ import annotations

from pathlib import Path

import click

from .images.template import PAPERS, TemplateSpec
from .jobs.commands import IMAGE_SIDE
from .learning.config import TrainConfig
from .limits import MAX_IMAGE_SIDE
from .models.config import FIELDS, LatentTransferConfig, ReconConfig
from .outlines.policy import CURVES, FOLLOWED

#: An input path (its existence is the job's to check: one line naming it).
in_path = click.Path(exists=False, path_type=Path)
#: A file that is read (a checkpoint, a dataset), its existence checked by click.
file_in = click.Path(exists=True, dir_okay=False, path_type=Path)
#: A file to write, named by the user.
file_out = click.Path(dir_okay=False, path_type=Path)
#: A folder to write into.
dir_out = click.Path(file_okay=False, path_type=Path)
#: The fonts a command writes.
FONT_FORMATS = ["ttf", "otf", "woff2", "ufo"]


def output(help: str = "File to write.", kind: str = "file"):
    """``-o/--output``: ``kind`` "file", "dir" (a folder) or "any"."""
    path = click.Path(dir_okay=kind != "file", file_okay=kind != "dir", path_type=Path)
    return click.option("-o", "--output", type=path, required=True, help=help)


def option(*names, **kw):
    """A ``click.option`` whose default shows in ``--help``."""
    return click.option(*names, show_default=True, **kw)


# --------------------------------------------------------------------------- parameter types


class IntList(click.ParamType):
    """Comma-separated integers (``--blocks 1,1,1,1``, ``--refine 0,20,80``); a bad list is a usage error."""

    name = "N,N,..."

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            return tuple(int(v) for v in str(value).split(","))
        except ValueError:
            self.fail(f"{value!r}: expected comma-separated integers such as 1,1,1,1", param, ctx)


class Checked(click.ParamType):
    """A value checked by a library function that raises :class:`Glyph2vecError` (a usage error here);
    ``convert`` gives what the command takes (the value itself, or the function's answer)."""

    name = "TEXT"

    def __init__(self, check, name: str, keep: bool = False):
        self.check, self.name, self.keep = check, name, keep

    def convert(self, value, param, ctx):
        from .errors import Glyph2vecError

        if not isinstance(value, str):
            return value
        try:
            answer = self.check(value)
        except Glyph2vecError as exc:
            self.fail(str(exc), param, ctx)
        return value if self.keep else answer


def _chars(value):
    from .charsets import parse_chars

    return parse_chars(value)


def _entries(value):
    from .charsets import parse_entries

    return parse_entries(value)


def _shard(value):
    from .jobs.batch import parse_shard

    return parse_shard(value)


#: ``--chars``: a set name (alnum, upper, lower, digits; joined by +) or the characters.
CHARS = Checked(_chars, "CHARS")
#: A sheet's or a template's letters (charsets.parse_entries: repeats and ligatures), passed on as given.
ENTRIES = Checked(_entries, "CHARS", keep=True)
#: ``--shard K/N``: the K-th of N shares of a batch.
SHARD = Checked(_shard, "K/N")


def font_name(ctx, param, value):
    """``--family`` / ``--style``: refused when empty or holding a control character
    (:func:`glyph2vec.names.check_font_name`); a family whose PostScript name must be cut says so."""
    from .errors import Glyph2vecError
    from .names import check_font_name, postscript_note

    if value is None:
        return None
    try:
        check_font_name(value, f"--{param.name}")
    except Glyph2vecError as exc:
        raise click.BadParameter(str(exc).split(": ", 1)[-1], ctx, param) from None
    note = postscript_note(value, "Regular") if param.name == "family" else None
    if note:
        click.echo(f"Warning: {note}", err=True)
    return value


# --------------------------------------------------------------------------- options shared by commands

output_file = output()
output_any = output("File or directory to write.", "any")
force = click.option("--force", is_flag=True, help="Overwrite existing output.")
ufo_curves = option("--ufo-curves", type=click.Choice(["quadratic", "cubic"]), default="quadratic",
                    help="Outlines of a .ufo output: quadratic (the TTF's points) or cubic (the same curves, "
                         "as many editors prefer).")
no_kern = click.option("--no-kern", is_flag=True,
                       help="Write no kern feature (default: pair kerning computed from the outlines).")
checkpoint = click.option("--checkpoint", type=file_out, default=None,
                          help="Reconstruction checkpoint (default: the one shipped in the package).")
transfer_checkpoint = click.option("--checkpoint", type=file_out, default=None,
                                   help="Transfer checkpoint (default: the one shipped in the package).")
size = option("--size", type=click.IntRange(min=1, max=MAX_IMAGE_SIDE), default=IMAGE_SIDE,
              help="Image side in pixels.")
tolerance = click.option(
    "--tolerance", type=click.FloatRange(min=0.0, min_open=True), default=None,
    help="Max distance of the fitted curves from the traced outline, font units (larger: fewer points) "
         f"[default: {CURVES['tolerance']:g} from a model's curves, {FOLLOWED['tolerance']:g} following an image].")
no_tidy = click.option("--no-tidy", is_flag=True,
                       help="Leave the outlines as fitted (default: tidied as a designer would: letters on "
                            "their zones, straight lines level or upright, stems of one width; see README).")
no_unicase = click.option("--no-unicase", is_flag=True,
                          help="A font of one case types nothing for the other (default: a letter whose other case "
                               "the font lacks stands for it, so a font of capitals types capitals for lowercase).")
no_hint = click.option("--no-hint", is_flag=True,
                       help="Write a TrueType font without hints (default: hinted by ttfautohint from its zones).")
fail_fast = click.option("--fail-fast", is_flag=True,
                         help="Stop at the first bad input (with --each: font) (default: go on, list them).")
json_out = click.option("--json", "json_out", type=file_out, default=None, help="Write the metrics as JSON here.")


def refine(default: int):
    return option("--refine", type=click.IntRange(min=0), default=default,
                  help="Test-time refinement steps on the curve parameters (0: the encoder's guess).")


def outlines(fn):
    """The options of a written font's outlines and tables, in one place for every command that writes one."""
    for opt in reversed([tolerance, no_tidy, no_hint, ufo_curves, no_kern, no_unicase]):
        fn = opt(fn)
    return fn


def each(what: str):
    """The options of a batch (``--each``), for vectorize and style-transfer."""
    def add(fn):
        for opt in reversed([
            click.option("--each", "each", type=dir_out, default=None,
                         help=f"Convert every {what} of this folder, one font each, into the folder -o "
                              "(resumable: fonts already done are skipped; see README, Batch)."),
            click.option("--shard", type=SHARD, default=None,
                         help="With --each: convert only the K-th of N shares of the fonts (for array jobs)."),
            click.option("--summary", type=file_out, default=None,
                         help="With --each: where to write the summary CSV [default: OUTDIR/summary.csv, "
                              "a shard's OUTDIR/summary-K-of-N.csv]."),
            fail_fast,
        ]):
            fn = opt(fn)
        return fn
    return add


def training(fn):
    """The options of every ``train`` command (defaults from :class:`TrainConfig` and :class:`ReconConfig`)."""
    d, r = TrainConfig(), ReconConfig()
    for opt in reversed([
        click.option("--data", type=in_path, required=True, help="Training dataset (.npz)."),
        click.option("--val", type=in_path, required=True, help="Validation dataset (.npz)."),
        click.option("--out", type=dir_out, required=True, help="Run directory (last.pt, best.pt)."),
        click.option("--steps", type=click.IntRange(min=1), default=None,
                     help=f"Optimisation steps [default: {d.steps}]; with --resume, a new total length."),
        option("--batch", type=click.IntRange(min=1), default=d.batch),
        option("--lr", type=float, default=d.lr, help="Adam learning rate."),
        option("--lr-final", type=float, default=d.lr_final, help="Learning rate at the end."),
        option("--width", type=click.IntRange(min=4), default=r.width, help="Encoder base width."),
        option("--blocks", type=IntList(), default=",".join(map(str, r.blocks)), help="Residual blocks per stage."),
        option("--seed", type=int, default=d.seed),
        option("--val-every", type=click.IntRange(min=1), default=d.val_every),
        option("--val-glyphs", type=click.IntRange(min=1), default=d.val_glyphs,
               help="Validation glyphs (a fixed, seeded subset of --val)."),
        option("--device", default="auto", help="auto, cpu or cuda."),
        click.option("--resume", is_flag=True, help="Continue from OUT/last.pt with its stored configs."),
        option("--threads", type=click.IntRange(min=0), default=d.threads,
               help="Torch threads on CPU (0: torch's default)."),
        click.option("--init", "init", type=file_in, default=None,
                     help="Start from this checkpoint's weights (fine-tuning; same model options); its "
                          "recorded wall and CPU time count toward the run's totals."),
    ]):
        fn = opt(fn)
    return fn


def field(default: str, help: str):
    return option("--field", type=click.Choice(FIELDS), default=default, help=help)


#: The latent model's option defaults: its config's (one place).
LATENT = LatentTransferConfig()
#: The template's option defaults: its spec's.
TEMPLATE = TemplateSpec()
#: The papers a template is laid out for.
PAPER_NAMES = list(PAPERS)
