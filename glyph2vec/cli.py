"""The ``glyph2vec`` command line: a thin shell over the library (options, messages, exit status); the
jobs live in :mod:`glyph2vec.jobs`. Only the entry point and the tests import it.

It starts fast: importing this module imports click and the torch-free configuration modules only
(option defaults come from :mod:`glyph2vec.learning.config`, :mod:`glyph2vec.models.config` and
:mod:`glyph2vec.outlines.policy`), so ``--version`` and every ``--help`` answer without torch; each
command imports what it runs."""

from __future__ import annotations

import sys
import time
from contextlib import closing
from dataclasses import replace
from pathlib import Path

import click

from . import __version__
from .errors import plural
from .files import refuse_inputs_as_outputs, unique_paths
from .limits import MAX_FRAMES, MAX_IMAGE_SIDE, MAX_STRIP_PIXELS
from .names import HEAVIEST_WEIGHT, LIGHTEST_WEIGHT

# --------------------------------------------------------------------------- options, defined once

def output_opt(help: str = "File to write.", kind: str = "file"):
    """``-o/--output``, defined once: ``kind`` "file", "dir" (a folder) or "any"."""
    path = click.Path(dir_okay=kind != "file", file_okay=kind != "dir", path_type=Path)
    return click.option("-o", "--output", type=path, required=True, help=help)


output_file = output_opt()
#: Names of a font written from a curves file (a UFO keeps its own).
DEFAULT_FAMILY, DEFAULT_STYLE = "Glyph2vec", "Regular"
output_any = output_opt("File or directory to write.", "any")
force = click.option("--force", is_flag=True, help="Overwrite existing output.")
ufo_curves = click.option("--ufo-curves", type=click.Choice(["quadratic", "cubic"]), default="quadratic",
                          show_default=True, help="Outlines of a .ufo output: quadratic (the TTF's points) or "
                                                  "cubic (the same curves, as many editors prefer).")
no_kern = click.option("--no-kern", is_flag=True,
                       help="Write no kern feature (default: pair kerning computed from the outlines).")
checkpoint = click.option("--checkpoint", type=click.Path(dir_okay=False, path_type=Path), default=None,
                          help="Reconstruction checkpoint (default: the one shipped in the package).")
#: Refinement steps that vectorize, reconstruct and explain run unless told otherwise; what
#: each number of steps buys and costs is measured in BENCHMARKS.md.
DEFAULT_REFINE_STEPS = 20
#: vectorize's: 0 (jobs.vectorize's default), since its outline follows the image anyway (on the
#: bench's 104 capitals IoU at 256 0.9801 without refinement, 0.9798 after 20 steps, which cost
#: 165 ms a glyph); curves.json then holds the encoder's curves (``--refine N`` refines them).
VECTORIZE_REFINE_STEPS = 0


def refine_opt(default: int):
    return click.option("--refine", type=click.IntRange(min=0), default=default, show_default=True,
                        help="Test-time refinement steps on the curve parameters (0: the encoder's guess).")
size_opt = click.option("--size", type=click.IntRange(min=1, max=MAX_IMAGE_SIDE), default=2048, show_default=True,
                        help="Image side in pixels.")


def png_output(output: Path) -> None:
    """A PNG's ``-o`` names a .png file (the format is PNG whatever the name, so the name must say so)."""
    if output.suffix.lower() != ".png":
        raise click.UsageError(f"-o {output}: writes a PNG image; give a name ending in .png")
in_path = click.Path(exists=False, path_type=Path)
def _tolerance_opt():
    from .outlines.policy import CURVES, FOLLOWED

    return click.option("--tolerance", type=click.FloatRange(min=0.0, min_open=True), default=None,
                        help="Max distance of the fitted curves from the traced outline, font units "
                             f"(larger: fewer points) [default: {CURVES['tolerance']:g} from a model's curves, "
                             f"{FOLLOWED['tolerance']:g} following an image].")


#: Fitting tolerance of exported outlines, font units; unset = outlines.fit's default for the outline's
#: source (``outlines.policy.CURVES`` / ``outlines.policy.FOLLOWED``, measured in BENCHMARKS.md).
tolerance_opt = _tolerance_opt()


no_tidy = click.option("--no-tidy", is_flag=True,
                       help="Leave the outlines as fitted (default: tidied as a designer would: letters on "
                            "their zones, straight lines level or upright, stems of one width; see README).")
no_unicase = click.option("--no-unicase", is_flag=True,
                          help="A font of one case types nothing for the other (default: a letter whose other case "
                               "the font lacks stands for it, so a font of capitals types capitals for lowercase).")
no_hint = click.option("--no-hint", is_flag=True,
                       help="Write a TrueType font without hints (default: hinted by ttfautohint from its zones).")


def _outline_settings(tolerance: float | None, tidy_off: bool = False):
    from .outlines.policy import OutlineSettings

    settings = OutlineSettings() if tolerance is None else OutlineSettings(tolerance=tolerance)
    return replace(settings, tidy=None) if tidy_off else settings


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


class Ctx:
    def __init__(self, verbosity: int, traceback: bool = False):
        self.verbosity = verbosity  # 0: errors only (-q), 1: what was written, 2+: detail (-v)
        self.traceback = traceback  # --debug: an error shows its traceback
        self.status = None  # the progress line drawn on the terminal (TerminalProgress), cleared for a message

    def echo(self, msg: str) -> None:
        """A line on stderr, the progress line (if any) cleared for it and drawn again under it."""
        if self.status is not None:
            self.status.clear()
        click.echo(msg, err=True)
        if self.status is not None and self.status.on:
            self.status.draw(force=True)

    def info(self, msg: str) -> None:
        if self.verbosity >= 1:
            self.echo(msg)

    def warn(self, msg: str) -> None:
        self.echo(f"Warning: {msg}")

    def debug(self, msg: str) -> None:
        if self.verbosity >= 2:
            self.echo(msg)


def fail(msg: str):
    raise click.ClickException(msg)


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


class CharSet(click.ParamType):
    """``--chars``: a set name (alnum, upper, lower, digits; joined by +) or the characters; an empty or
    malformed one is a usage error (:func:`glyph2vec.charsets.parse_chars`'s rule)."""

    name = "CHARS"

    def __init__(self, spaced: bool = False):
        self.spaced = spaced  # a sheet's letters (charsets.parse_entries: repeats and ligatures), passed on as given

    def convert(self, value, param, ctx):
        from .charsets import parse_chars, parse_entries
        from .errors import Glyph2vecError

        try:
            chars = parse_entries(value) if self.spaced else parse_chars(value)
        except Glyph2vecError as exc:
            self.fail(str(exc), param, ctx)
        return value if self.spaced else chars


def emit_json(metrics: dict, path: Path | None) -> None:
    """Print the metrics as JSON, and write them to ``path`` too when given (checked before the work by
    :func:`check_output`)."""
    import json

    from .files import write_atomic

    text = json.dumps(metrics, indent=1)
    click.echo(text)
    if path:
        write_atomic(path, text + "\n")



def check_output(path: Path, overwrite: bool) -> None:
    """The jobs' output-path rule (:func:`glyph2vec.files.check_writable`), before any work."""
    from .files import check_writable

    check_writable(path, overwrite)


def _load_model(path: Path | None):
    from .models.recon import ReconModel
    from .models.checkpoint import load_checkpoint
    from .models.inference import default_checkpoint

    path = path or default_checkpoint()
    return load_checkpoint(path, ReconModel)[0]


def _load_image(path: Path):
    from .images.normalize import load_glyph_image

    return load_glyph_image(path)


def _curves_of(model, image, refine_steps: int):
    from .models.inference import curves_of

    return curves_of(model, image, refine_steps)


class Shell(click.Group):
    """The command group; every user error (:class:`Glyph2vecError`) becomes one line and exit status 1
    here, once for all commands (``--debug`` shows the traceback instead)."""

    def invoke(self, ctx):
        from .errors import Glyph2vecError, one_line, os_error_line
        from .interrupts import exit_status, stops_raised

        try:
            with stops_raised():  # SIGTERM and SIGHUP end a command as Ctrl-C does
                return super().invoke(ctx)
        except Glyph2vecError as exc:
            if ctx.obj is not None and ctx.obj.traceback:
                raise
            raise click.ClickException(one_line(str(exc))) from None
        except OSError as exc:  # a full disk, a folder that is a file, a file gone: the file and the problem
            if ctx.obj is not None and ctx.obj.traceback:
                raise
            raise click.ClickException(one_line(os_error_line(exc))) from None
        except KeyboardInterrupt as exc:
            name = getattr(exc, "name", "SIGINT")
            click.echo("interrupted" if name == "SIGINT" else f"stopped ({name})", err=True)
            sys.exit(exit_status(exc))


@click.group(cls=Shell, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="glyph2vec")
@click.option("-q", "--quiet", "quiet", is_flag=True, help="Only errors.")
@click.option("-v", "--verbose", count=True, help="More detail (repeatable).")
@click.option("--debug", is_flag=True, help="Show the traceback of an error.")
@click.pass_context
def main(ctx, quiet, verbose, debug):
    """glyph2vec: glyph images <-> implicit quadratic curves <-> SVG and fonts.

    Exit status: 0 success, 1 an input or output problem (one line on stderr names the file),
    2 a usage error, 128 + the signal's number when stopped from outside (130 Ctrl-C, 143 SIGTERM,
    129 SIGHUP; a batch writes its summary so far first)."""
    ctx.obj = Ctx(0 if quiet else 1 + verbose, debug)


# --------------------------------------------------------------------------- core


def _load_curves(path: Path):
    from .shapes.curves import load_curves

    return load_curves(path)  # a CurvesError is a Glyph2vecError: one line, from the shell


@main.command()
@click.argument("curves_file", type=in_path)
@size_opt
@click.option("--char", default=None, help="Character to render (default: the first in the file).")
@output_file
@force
@click.pass_obj
def render(obj, curves_file, size, char, output, force):
    """Render one glyph of a curves file to a PNG at any size."""
    png_output(output)
    from .shapes.raster import render as render_field, save_png

    curves = _load_curves(curves_file)
    if not curves.glyphs:
        fail(f"{curves_file}: the file has no glyphs")
    char = char if char is not None else sorted(curves.glyphs)[0]
    if char not in curves.glyphs:
        fail(f"{curves_file}: no glyph for {char!r} (has {''.join(sorted(curves.glyphs))})")
    check_output(output, force)
    t = time.time()
    image = render_field(curves.glyphs[char], size)
    save_png(image, output)
    obj.info(f"wrote {output} ({size}x{size}, {time.time() - t:.2f} s)")


@main.command()
@click.argument("curves_file", type=in_path)
@output_any
@click.option("--family", default=None, callback=font_name, help="Font family name [default: a UFO's own, else Glyph2vec].")
@click.option("--style", default=None, callback=font_name, help="Font style name [default: a UFO's own, else Regular].")
@click.option("--now", "stamp_now", is_flag=True,
              help="Stamp head.created/modified with the current time (default: a fixed date, reproducible bytes).")
@tolerance_opt
@no_tidy
@no_hint
@ufo_curves
@no_kern
@no_unicase
@force
@click.pass_obj
def export(obj, curves_file, output, family, style, stamp_now, tolerance, no_tidy, no_hint, ufo_curves, no_kern,
           no_unicase, force):
    """Export a curves file, or a UFO (a designer's edited source), as a font (.ttf .otf .woff2 .ufo)
    or SVGs into a directory. A UFO's own kerning is kept (else it is computed from the outlines)."""
    from .fonts.build import FIXED_TIMESTAMP
    from .jobs.export import export as run_export, export_outlines

    is_ufo = curves_file.suffix.lower() == ".ufo"
    if not is_ufo:
        curves = _load_curves(curves_file)
        if not curves.glyphs:
            fail(f"{curves_file}: the file has no glyphs")
    stamp = None if stamp_now else FIXED_TIMESTAMP
    if is_ufo:
        from .fonts.ufo import read_ufo

        ufo = read_ufo(curves_file)  # its own names are kept unless --family/--style are given
        written = export_outlines(ufo.outlines, output, family=family or ufo.family or DEFAULT_FAMILY,
                                  style=style or ufo.style or DEFAULT_STYLE, timestamp=stamp, kern=not no_kern,
                                  pairs=ufo.pairs, ufo_curves=ufo_curves, source={"ufo": curves_file},
                                  hint=not no_hint, unicase=not no_unicase, force=force)
    else:
        written = run_export(curves, output, family=family or DEFAULT_FAMILY, style=style or DEFAULT_STYLE,
                             settings=_outline_settings(tolerance, no_tidy),
                             timestamp=stamp, kern=not no_kern, ufo_curves=ufo_curves, hint=not no_hint,
                             unicase=not no_unicase, force=force)
    obj.info(f"wrote {plural(len(written), 'file')} to {output}")


# --------------------------------------------------------------------------- dataset


@main.group()
def dataset():
    """Build and inspect glyph image datasets from font files."""


@dataset.command("build")
@click.argument("inputs", nargs=-1, required=True, type=in_path)
@output_file
@click.option("--chars", type=CharSet(), default="upper", show_default=True,
              help="Characters to render: a set (upper, lower, digits, alnum = A-Z a-z 0-9; join with +) "
                   "or the characters themselves.")
@click.option("--size", type=click.IntRange(min=8, max=2048), default=64, show_default=True, help="Image side.")
@click.option("--jobs", type=click.IntRange(min=1), default=None, help="Worker processes (default: all cores).")
@force
@click.pass_obj
def dataset_build(obj, inputs, output, chars, size, jobs, force):
    """Render glyph images from fonts, folders of fonts or list files."""
    from .learning.dataset import build_dataset, collect_font_paths, save_dataset

    check_output(output, force)
    paths = collect_font_paths(inputs)
    if not paths:
        fail("no font files found in " + ", ".join(map(str, inputs)))
    t = time.time()
    with click.progressbar(length=len(paths), label="fonts", file=sys.stderr,
                           hidden=obj.verbosity == 0) as bar:
        ds, report = build_dataset(paths, chars, size, jobs, progress=bar.update)
    for reason, example in sorted(report.examples.items()):
        obj.info(f"skipped ({reason}), e.g. {example}")
    obj.info(report.summary() + f" in {time.time() - t:.1f} s")
    if len(ds) == 0:
        fail("no usable fonts; nothing written")
    save_dataset(ds, output)
    obj.info(f"wrote {output}: {plural(len(ds), 'font')} x {plural(len(ds.chars), 'char')} at {size}x{size}")


@dataset.command("show")
@click.argument("data", type=in_path)
@output_file
@click.option("--fonts", type=click.IntRange(min=1), default=16, show_default=True, help="Rows (fonts) to show.")
@force
@click.pass_obj
def dataset_show(obj, data, output, fonts, force):
    """Contact sheet of a dataset: one row per font."""
    png_output(output)
    from .files import png_bytes, write_atomic
    from .learning.dataset import contact_sheet, load_dataset

    ds = load_dataset(data)
    check_output(output, force)
    write_atomic(output, png_bytes(contact_sheet(ds, fonts)))
    obj.info(f"wrote {output}")


# --------------------------------------------------------------------------- training


@main.group()
def train():
    """Train models."""


def _train_options(fn):
    """Options shared by every ``train`` command (defined once; defaults from :class:`TrainConfig`)."""
    from .learning.config import TrainConfig
    from .models.config import ReconConfig

    d, r = TrainConfig(), ReconConfig()
    opts = [
        click.option("--data", type=in_path, required=True, help="Training dataset (.npz)."),
        click.option("--val", type=in_path, required=True, help="Validation dataset (.npz)."),
        click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
                     help="Run directory (last.pt, best.pt)."),
        click.option("--steps", type=click.IntRange(min=1), default=None,
                     help=f"Optimisation steps [default: {d.steps}]; with --resume, a new total length."),
        click.option("--batch", type=click.IntRange(min=1), default=d.batch, show_default=True),
        click.option("--lr", type=float, default=d.lr, show_default=True, help="Adam learning rate."),
        click.option("--lr-final", type=float, default=d.lr_final, show_default=True,
                     help="Learning rate at the end."),
        click.option("--width", type=click.IntRange(min=4), default=r.width, show_default=True,
                     help="Encoder base width."),
        click.option("--blocks", type=IntList(), default=",".join(map(str, r.blocks)), show_default=True,
                     help="Residual blocks per stage."),
        click.option("--seed", type=int, default=d.seed, show_default=True),
        click.option("--val-every", type=click.IntRange(min=1), default=d.val_every, show_default=True),
        click.option("--val-glyphs", type=click.IntRange(min=1), default=d.val_glyphs, show_default=True,
                     help="Validation glyphs (a fixed, seeded subset of --val)."),
        click.option("--device", default="auto", show_default=True, help="auto, cpu or cuda."),
        click.option("--resume", is_flag=True, help="Continue from OUT/last.pt with its stored configs."),
        click.option("--threads", type=click.IntRange(min=0), default=d.threads, show_default=True,
                     help="Torch threads on CPU (0: torch's default)."),
        click.option("--init", "init", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
                     help="Start from this checkpoint's weights (fine-tuning; same model options); its "
                          "recorded wall and CPU time count toward the run's totals."),
    ]
    for opt in reversed(opts):
        fn = opt(fn)
    return fn


def _run_training(obj, model_cfg_fn, data, val, out, steps, batch, lr, lr_final, width, blocks, seed, val_every,
                  val_glyphs, device, resume, threads, init=None, target=None, **extra):
    """``model_cfg_fn(width, blocks, train_dataset)`` builds the model config."""
    from .learning.dataset import load_dataset, same_glyphs
    from .learning.config import TrainConfig
    from .learning.train import train as run_train

    train_ds, val_ds = load_dataset(data), load_dataset(val)
    target_ds = load_dataset(target) if target else None
    if target_ds is not None and not same_glyphs(target_ds, train_ds):
        fail(f"{target}: not the same fonts and chars as {data}")
    blocks_t = tuple(blocks)
    if (out / "last.pt").exists() and not resume:
        fail(f"{out}: holds a run already (use --resume to continue it)")
    tcfg = TrainConfig(steps=steps or TrainConfig.steps, batch=batch, lr=lr, lr_final=lr_final, seed=seed,
                       val_every=val_every, val_glyphs=val_glyphs, threads=threads, init=str(init) if init else "",
                       **extra)
    run_train(model_cfg_fn(width, blocks_t, train_ds), tcfg, train_ds, val_ds, out, resume=resume, device=device,
              log=obj.info, steps=steps if resume else None, threads=threads or None, target_ds=target_ds)


@train.command("recon")
@_train_options
@click.option("--field", type=click.Choice(["exact", "distance", "relaxed"]), default="exact", show_default=True,
              help="Training field: exact min/max through a sigmoid, the same as a distance in pixels, "
                   "or the paper's relaxed sum.")
@click.option("--lines-only", is_flag=True, help="Ablation: straight lines only.")
@click.option("--tau", "tau", type=(float, float), default=(0.0, 0.0), show_default=True, metavar="START END",
              help="Smooth max/min temperature of the distance field (field units), annealed from START to "
                   "END over the first 60%% of the steps, hard afterwards.")
@click.option("--pixels", type=click.IntRange(min=0), default=0, show_default=True,
              help="Pixels sampled per step for the loss (0: all).")
@click.option("--revive", type=click.FloatRange(min=0.0, max=1.0), default=0.0, show_default=True,
              help="At the start, primitives owning less than this share of the ink become copies of used ones.")
@click.option("--target", type=in_path, default=None,
              help="The training fonts rendered at a higher --size (same fonts and chars as --data): "
                   "the loss compares the field with its pixels.")
@click.pass_obj
def train_recon(obj, field, lines_only, tau, pixels, revive, target, **kw):
    """Train the reconstruction model (image -> curves)."""
    from .models.config import ReconConfig

    if tau[0] > 0 and field != "distance":
        fail("--tau smooths the distance field only: add --field distance")
    _run_training(obj, lambda w, b, _: ReconConfig(width=w, blocks=b, field=field, lines_only=lines_only),
                  tau_start=tau[0], tau_end=tau[1], pixels=pixels,
                  revive_below=revive, target=target, **kw)


@train.command("vae")
@_train_options
@click.option("--beta", type=float, default=1e-3, show_default=True, help="KL weight against per-pixel L2.")
@click.pass_obj
def train_vae(obj, beta, **kw):
    """Train the VAE baseline on the same data."""
    from .models.config import VAEConfig

    _run_training(obj, lambda w, b, _: VAEConfig(width=w, blocks=b, beta=beta), **kw)


@train.command("transfer")
@_train_options
@click.option("--recon", "warm", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
              help="Start E_I and M_param from this reconstruction checkpoint (same --width/--blocks/--field); "
                   "its recorded cost counts toward the run's totals.")
@click.option("--field", type=click.Choice(["exact", "distance", "relaxed"]), default="distance", show_default=True,
              help="Training field (the paper's relaxed field collapsed here; see TRAINING_NOTES.md).")
@click.option("--lines-only", is_flag=True, help="Ablation: straight lines instead of curves.")
@click.option("--no-classifier", is_flag=True, help="Ablation: no auxiliary character classifier.")
@click.option("--no-disentangle", is_flag=True,
              help="Ablation: style and content images stacked as channels into one encoder.")
@click.option("--pixels", type=click.IntRange(min=0), default=1024, show_default=True,
              help="Pixels sampled per step for L_rec (0: all).")
@click.option("--content-font", default="gf-abeezee-400-normal.ttf", show_default=True,
              help="File name of the content font in --data (its glyphs are the content references).")
@click.option("--frozen-base", is_flag=True,
              help="Keep E_I and M_param as --recon gives them and train in its latent space (codes computed once).")
@click.option("--latent-pretrain", type=click.IntRange(min=0), default=0, show_default=True,
              help="With --frozen-base: steps of M_sep/M_merge on the latent terms alone before the full loss.")
@click.pass_obj
def train_transfer(obj, warm, field, lines_only, no_classifier, no_disentangle, pixels, content_font, frozen_base,
                   latent_pretrain, **kw):
    """Train the one-shot style-transfer model (disentangled encoder + character classifier)."""
    from .models.config import ReconConfig, TransferConfig

    def build(w, b, ds):
        return TransferConfig(recon=ReconConfig(width=w, blocks=b, field=field, lines_only=lines_only),
                              chars=ds.chars, classifier=not no_classifier, disentangle=not no_disentangle,
                              content_font=content_font, frozen_base=frozen_base,
                              latent_pretrain_steps=latent_pretrain)

    _run_training(obj, build, pixels=pixels, warm_start=str(warm) if warm else "", **kw)


def _latent_defaults():
    from .models.config import LatentTransferConfig  # torch-free

    return LatentTransferConfig()


LATENT_DEFAULTS = _latent_defaults()  # the latent model's option defaults: its config's (one place)


@train.command("latent")
@_train_options
@click.option("--base", "warm", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
              help="E_I and M_param (frozen) and the classifier from this checkpoint: a disentangled transfer "
                   "model's or a reconstruction model's [default: the shipped transfer.pt].")
@click.option("--neighbours", type=click.IntRange(min=1), default=LATENT_DEFAULTS.neighbours, show_default=True,
              help="Training fonts retrieved per reference (kNN + offset, the answer the model corrects).")
@click.option("--mlp-width", type=click.IntRange(min=8), default=LATENT_DEFAULTS.width, show_default=True,
              help="Hidden width of the correction MLP.")
@click.option("--mlp-layers", type=click.IntRange(min=1), default=LATENT_DEFAULTS.layers, show_default=True,
              help="Hidden layers of the correction MLP.")
@click.option("--bank-dims", type=click.IntRange(min=1), default=LATENT_DEFAULTS.bank_dims, show_default=True,
              help="Principal components of the training codes kept in the model's bank.")
@click.option("--lambda-image", type=click.FloatRange(min=0.0), default=LATENT_DEFAULTS.lambda_image,
              show_default=True, help="Weight of the decoded prediction's L_rec against the target glyph "
                                      "(a fine-tune after the codes, e.g. with --init).")
@click.option("--pixels", type=click.IntRange(min=0), default=1024, show_default=True,
              help="Pixels sampled per step for that L_rec (0: all).")
@click.pass_obj
def train_latent(obj, warm, neighbours, mlp_width, mlp_layers, bank_dims, lambda_image, pixels, **kw):
    """Train the latent transfer model: retrieval of training fonts by the reference's code, then a learned
    correction, trained on the training glyphs' codes (computed once) -- minutes on a CPU."""
    from .learning.train import latent_config
    from .models.inference import default_transfer_checkpoint

    base = warm or default_transfer_checkpoint()
    _run_training(obj, lambda w, b, ds: latent_config(base, ds.chars, neighbours=neighbours, width=mlp_width,
                                                      layers=mlp_layers, bank_dims=bank_dims,
                                                      lambda_image=lambda_image),
                  warm_start=str(base), pixels=pixels, **kw)


# --------------------------------------------------------------------------- model commands


@main.command()
@click.argument("image", type=in_path)
@size_opt
@output_file
@checkpoint
@refine_opt(DEFAULT_REFINE_STEPS)
@no_tidy
@force
@click.pass_obj
def reconstruct(obj, image, size, output, checkpoint, refine, no_tidy, force):
    """Reconstruct a glyph image at any resolution (e.g. 64x64 in, 2048x2048 out), rendered from the
    outline a font gets from the curves (the decoder's seams smoothed away, the outline tidied)."""
    png_output(output)
    from .jobs.figures import reconstruction
    from .shapes.raster import save_png

    check_output(output, force)
    image = reconstruction(_load_model(checkpoint), _load_image(image), size, refine, _outline_settings(None, no_tidy))
    save_png(image, output)
    obj.info(f"wrote {output} ({size}x{size})")


fail_fast = click.option("--fail-fast", is_flag=True,
                         help="Stop at the first bad input (with --each: font) (default: go on, list them).")


def _report_failures(obj, report) -> None:
    """Each input that failed: one line in the one error form (``Error: <file>: <problem>``)."""
    from .errors import one_line

    for line in report.failures:
        click.echo(f"Error: {one_line(line)}", err=True)


# --------------------------------------------------------------------------- batches (--each)

class Shard(click.ParamType):
    """``--shard K/N``: the K-th of N shares of a batch; a malformed one is a usage error."""

    name = "K/N"

    def convert(self, value, param, ctx):
        from .errors import Glyph2vecError
        from .jobs.batch import parse_shard

        if isinstance(value, tuple):
            return value
        try:
            return parse_shard(value)
        except Glyph2vecError as exc:
            self.fail(str(exc), param, ctx)


def each_options(what: str):
    """The options of a batch (``--each``), defined once for vectorize and style-transfer."""
    def add(fn):
        for opt in reversed([
            click.option("--each", "each", type=click.Path(file_okay=False, path_type=Path), default=None,
                         help=f"Convert every {what} of this folder, one font each, into the folder -o "
                              "(resumable: fonts already done are skipped; see README, Batch)."),
            click.option("--shard", type=Shard(), default=None,
                         help="With --each: convert only the K-th of N shares of the fonts (for array jobs)."),
            click.option("--summary", type=click.Path(dir_okay=False, path_type=Path), default=None,
                         help="With --each: where to write the summary CSV [default: OUTDIR/summary.csv, "
                              "a shard's OUTDIR/summary-K-of-N.csv]."),
            fail_fast,
        ]):
            fn = opt(fn)
        return fn
    return add


def refuse_with_each(each, given: dict) -> None:
    """Options that name one font's files do not go with --each (and --each's own need it)."""
    if each is None:
        for name, value in given.items():
            if name in ("--shard", "--summary", "--format") and value is not None:
                raise click.UsageError(f"{name} goes with --each (a batch of fonts)")
        return
    for name, value in given.items():
        if name not in ("--shard", "--summary", "--format") and value not in (None, (), False):
            raise click.UsageError(f"{name} does not go with --each (each font's files are named by the batch)")


def run_each(obj, root: Path, outdir: Path, converter, jobs: int | None, force: bool, fail_fast: bool,
             part, summary: Path | None) -> None:
    """Run a batch (:func:`glyph2vec.jobs.batch.run_batch`) with its progress, summary and exit status."""
    from .jobs.batch import (FAILED, SKIPPED, WRITTEN, check_batch_paths, default_jobs, default_summary, find_fonts,
                             run_batch, shard)
    from .parallel import usable_cpus

    fonts = find_fonts(root, exclude=outdir)
    if part is not None:
        fonts = shard(fonts, *part)
    summary = summary or default_summary(outdir, part)
    check_batch_paths(root, outdir, summary, fonts, converter, force)
    from .jobs.terminal import BatchProgress

    progress = BatchProgress(obj)  # the batch's bar or log
    t = time.perf_counter()
    jobs = jobs or default_jobs(fonts, converter, usable_cpus())
    results = run_batch(fonts, outdir, converter, jobs, force, fail_fast, summary, part,
                        on_start=progress.start, on_result=progress.result, on_begin=progress.begin)
    counts = {s: sum(r.status == s for r in results) for s in (WRITTEN, SKIPPED, FAILED)}
    obj.info(f"{plural(len(fonts), 'font')}: {counts[WRITTEN]} written, {counts[SKIPPED]} skipped, "
             f"{counts[FAILED]} failed in {time.perf_counter() - t:.1f} s; summary in {summary}")
    if counts[FAILED]:
        sys.exit(1)


@main.command()
@click.argument("inputs", nargs=-1, type=in_path)
@output_opt("Directory for the SVGs and the curves file (with --each: for the fonts).", "dir")
@click.option("--font", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write a font (.ttf .otf .woff2, or a .ufo source) from images whose names name characters.")
@click.option("--format", "fmt", type=click.Choice(["ttf", "otf", "woff2", "ufo"]), default=None,
              help="With --each: the fonts' format [default: ttf].")
@click.option("--family", default="Glyph2vec", show_default=True, callback=font_name,
              help="Font family name (with --each: followed by each font's name).")
@click.option("--style", default="Regular", show_default=True, callback=font_name, help="Font style name.")
@checkpoint
@refine_opt(VECTORIZE_REFINE_STEPS)
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="CPUs to use: torch threads for one font; with --each, fonts converted at once, each in a "
                   "worker of about 0.5 GB [default: the CPUs this process may use; with --each, one worker "
                   "per 60 glyphs to make, at most one a CPU].")
@tolerance_opt
@no_tidy
@no_hint
@ufo_curves
@no_kern
@no_unicase
@click.option("--no-recognise", is_flag=True,
              help="Do not read the letter of images whose names name none (default: the shipped transfer "
                   "model's classifier reads it; confident readings join the font).")
@click.option("--no-follow", is_flag=True,
              help="Outline the model's curves as they are (default: the outline follows the image where the "
                   "curves do not, see BENCHMARKS.md).")
@click.option("--chars", "sheet_chars", type=CharSet(spaced=True), default=None,
              help="The letters of a sheet (one image of several glyphs) in reading order: rows top to bottom, "
                   "left to right; whitespace ignored; a set name (alnum, upper, lower, digits) works too; a "
                   "letter named again is its next sample (an alternate, cycled by calt), {fi} or f_i a ligature "
                   "[default: each glyph read by the classifier]. With --each: of every sheet.")
@click.option("--preview", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="With a sheet: also write a PNG of it with each found glyph boxed and labelled "
                   "(with --each, every sheet's is written as OUTDIR/<name>-preview.png).")
@click.option("--template", "template_pages", is_flag=True,
              help="Read the images as the pages of a filled `glyph2vec template` and refuse any that is not "
                   "(default: a page with the template's corner marks is read as one).")
@each_options("subfolder of glyph images or sheet image")
@force
@click.pass_obj
def vectorize(obj, inputs, output, font, fmt, family, style, checkpoint, refine, jobs, tolerance, no_tidy, no_hint,
              ufo_curves, no_kern, no_unicase, no_recognise, no_follow, sheet_chars, preview, template_pages, each, shard, summary,
              fail_fast, force):
    """Glyph images (files or folders) of one font -> one SVG each, a curves file and optionally a font.

    Images are read through the normalisation that `glyph2vec preprocess` shows; images named
    after characters (A.png, a.png, A_.png, U+0041.png, uni0041.png) share one scale. One image
    of several glyphs (a sheet of letters) is split into its glyphs, one scale and baseline a row.

    With --each ROOT, every subfolder and sheet image of ROOT is one font, written as
    OUTDIR/<name>.ttf with its SVGs in OUTDIR/<name>/."""
    refuse_with_each(each, {"INPUTS": inputs, "--font": font, "--preview": preview, "--shard": shard,
                            "--summary": summary, "--format": fmt, "--template": template_pages})
    from .jobs.each import VectorizeEach

    options = VectorizeEach(fmt=fmt or "ttf", checkpoint=checkpoint, refine_steps=refine,  # each option mapped once
                            settings=_outline_settings(tolerance, no_tidy), kern=not no_kern, hint=not no_hint,
                            recognise=not no_recognise, follow=not no_follow, ufo_curves=ufo_curves,
                            sheet_chars=sheet_chars, family=family, style=style, unicase=not no_unicase)
    if each is not None:
        run_each(obj, each, output, options, jobs, force, fail_fast, shard, summary)
        return
    if not inputs:
        raise click.UsageError("give the glyph images (files or folders), or --each ROOT for a batch of fonts")
    from .outlines.fit import OutlineWorkers, PARALLEL_MIN_GLYPHS
    from .images.normalize import collect_images
    from .images.sheet import glyphs_expected

    paths = collect_images(inputs)
    if not paths:
        fail("no images found in " + ", ".join(map(str, inputs)))
    refuse_inputs_as_outputs([output, font, preview], inputs)
    from .jobs.terminal import TerminalProgress

    progress = TerminalProgress(obj)  # the stage and glyphs on one line, on a terminal
    progress.stage("loading the model")
    # the outline workers start first: they import the back end while torch and the model load
    with OutlineWorkers(None if glyphs_expected(paths) >= PARALLEL_MIN_GLYPHS else 1) as workers, closing(progress):
        from .jobs.vectorize import classifier_for, recon_model, vectorize as run_vectorize
        from .models.inference import use_threads

        use_threads(jobs)
        model = recon_model(options.checkpoint)
        recogniser = classifier_for(paths, sheet_chars) if options.recognise else None
        report = run_vectorize(model, paths, output, font, force=force, fail_fast=fail_fast, family=family,
                               recogniser=recogniser, sheet_chars=sheet_chars, preview=preview, workers=workers,
                               template=template_pages, progress=progress, **options.vectorize_options())
    for line in report.notes:
        obj.info(line)
    _report_failures(obj, report)
    if font is not None and Path(font) in report.written:
        obj.info(f"wrote {font}")
    if preview is not None and Path(preview) in report.written:
        obj.info(f"wrote {preview}")
    if report.glyphs:
        obj.info(f"vectorized {plural(report.glyphs, 'glyph')} from {plural(len(paths), 'image')} into {output}")
    obj.debug("stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in report.timings.items()))
    if report.failures:
        sys.exit(1)


def _template_defaults():
    from .images.template import PAPERS, TemplateSpec  # plain Python: no numpy, no torch

    return TemplateSpec(), list(PAPERS)


_TEMPLATE, _PAPERS = _template_defaults()


class EntrySet(click.ParamType):
    """A template's ``--chars``: set names, characters, ``{fi}`` or ``f_i`` ligatures
    (:func:`glyph2vec.charsets.parse_entries`); a malformed one is a usage error."""

    name = "CHARS"

    def convert(self, value, param, ctx):
        from .charsets import parse_entries
        from .errors import Glyph2vecError

        try:
            parse_entries(value)
        except Glyph2vecError as exc:
            self.fail(str(exc), param, ctx)
        return value


@main.command()
@output_opt("template.pdf (every page), or template.png / template.svg (one file a page: template-2.png ...).")
@click.option("--chars", type=EntrySet(), default=_TEMPLATE.chars, show_default=True,
              help="The characters: set names (alnum, upper, lower, digits; joined by +), the characters "
                   "themselves, or ligatures as {fi} or f_i.")
@click.option("--samples", type=click.IntRange(min=1, max=9), default=_TEMPLATE.samples, show_default=True,
              help="Cells for each character; the second and later samples become alternates that the font "
                   "cycles through (calt).")
@click.option("--ligatures", default=_TEMPLATE.ligatures, metavar="'fi fl ...'",
              help="Ligatures, one cell each, space separated (f_i also works); the font sets them for their "
                   "letters (liga).")
@click.option("--paper", type=click.Choice(_PAPERS), default=_TEMPLATE.paper, show_default=True)
@click.option("--cell", type=click.FloatRange(min=1.0), default=_TEMPLATE.cell, show_default=True,
              help="Writing-area side of a cell, mm.")
@force
@click.pass_obj
def template(obj, output, chars, samples, ligatures, paper, cell, force):
    """A handwriting template to print: one labelled cell per character with guide lines, corner marks
    and a layout code. Fill it in, photograph or scan it, and `glyph2vec vectorize PAGE.jpg -o DIR
    --font f.ttf` reads it back (no --chars: the page names its cells)."""
    from .files import check_writable, write_atomic
    from .images.template import TEMPLATE_FORMATS, TemplateSpec, template_files

    fmt = output.suffix.lower().lstrip(".")
    if fmt not in TEMPLATE_FORMATS:
        fail(f"{output}: unknown template type {output.suffix!r} (use .pdf, .png or .svg)")
    from .errors import Glyph2vecError

    try:  # the options' values are checked as the layout is made: a bad one is a usage error (exit 2)
        files = template_files(TemplateSpec(chars, samples, ligatures, paper, cell), output, fmt)
    except Glyph2vecError as exc:
        raise click.UsageError(str(exc)) from None
    for path in files:
        check_writable(path, force)
    for path, data in files.items():
        write_atomic(path, data)
    obj.info(f"wrote {', '.join(map(str, files))}")


@main.command()
@click.argument("inputs", nargs=-1, required=True, type=in_path)
@output_opt("Directory for the normalised 64x64 images and contact.png.", "dir")
@fail_fast
@force
@click.pass_obj
def preprocess(obj, inputs, output, fail_fast, force):
    """Show exactly what the models see: every image normalised as vectorize and style-transfer read it."""
    from .images.normalize import collect_images
    from .jobs.vectorize import preprocess as run_preprocess

    paths = collect_images(inputs)
    if not paths:
        fail("no images found in " + ", ".join(map(str, inputs)))
    refuse_inputs_as_outputs([output], inputs)
    report = run_preprocess(paths, output, force, fail_fast)
    _report_failures(obj, report)
    if report.glyphs:
        obj.info(f"normalised {plural(report.glyphs, 'glyph')} from {plural(len(paths), 'image')} into {output}")
    if report.failures:
        sys.exit(1)


@main.command()
@click.argument("font", type=click.Path(dir_okay=False, path_type=Path))
@output_opt("specimen.png or specimen.html")
@click.option("--compare", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="A second font set under each line (e.g. the true font), labelled by its name.")
@click.option("--text", default=None, help="Text to set in place of the sample and the pangram (and in the "
                                           "waterfall).")
@force
@click.pass_obj
def specimen(obj, font, output, compare, text, force):
    """Set a font in text: the alphabet, "Hamburgefonstiv 0123456789" (or --text), a pangram and a waterfall
    (12-200 px). The characters the font lacks are named at the top (they are left out of the lines); a
    unicase font (capitals typed for lowercase) shows its alphabet once."""
    from .files import check_writable
    from .fonts.specimen import specimen_html, specimen_png

    if text is not None and not text.strip():
        raise click.UsageError("--text: the text is empty")
    check_writable(output, force)
    suffix = output.suffix.lower()
    if suffix not in (".png", ".html", ".htm"):
        fail(f"{output}: unknown specimen type {output.suffix!r} (use .png or .html)")
    (specimen_png if suffix == ".png" else specimen_html)(font, output, compare, text)
    obj.info(f"wrote {output}")


#: The weights a family may ask for (OS/2 usWeightClass).
LIGHTEST, HEAVIEST = LIGHTEST_WEIGHT, HEAVIEST_WEIGHT


def _check_weights(weights: tuple, style: str, single: dict) -> None:
    """--weights: each within 100-900, none twice, with no option that names one font's files or style."""
    bad = [w for w in weights if not LIGHTEST <= w <= HEAVIEST]
    if bad:
        raise click.UsageError(f"--weights: {bad[0]} is outside {LIGHTEST}-{HEAVIEST}")
    if len(set(weights)) != len(weights):
        raise click.UsageError("--weights: a weight given twice")
    if style != "Regular":
        raise click.UsageError("--style does not go with --weights (each font's style is its weight's name)")
    for name, value in single.items():
        if value is not None:
            raise click.UsageError(f"{name} does not go with --weights (it names one font's files)")


@main.command("style-transfer")
@click.argument("refs", nargs=-1, type=in_path)
@output_opt("Font to write (.ttf .otf .woff2, or .ufo: a source for font editors); with --each, the folder "
            "for the fonts.", "any")
@click.option("--format", "fmt", type=click.Choice(["ttf", "otf", "woff2", "ufo"]), default=None,
              help="Font format [default: from the suffix of -o].")
@click.option("--family", default="Glyph2vec Transfer", show_default=True, callback=font_name,
              help="Font family name (with --each: followed by each font's name).")
@click.option("--style", default="Regular", show_default=True, callback=font_name, help="Font style name.")
@click.option("--char", "ref_char", default=None,
              help="The reference's letter (one reference; default: from its file name, else recognised).")
@click.option("--chars", type=CharSet(), default=None,
              help="Characters to generate (a set name or the characters; default: the model's whole set).")
@click.option("--refine", type=click.IntRange(min=0), default=None,
              help="Style refinement steps [default: the measured default, see BENCHMARKS.md].")
@click.option("--svg-dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Also write one SVG per glyph here.")
@click.option("--curves", "curves_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the curves file here.")
@click.option("--preview", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write a specimen PNG of the new font (alphabet and a sample line).")
@click.option("--checkpoint", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Transfer checkpoint (default: the one shipped in the package).")
@click.option("--as-solid", is_flag=True,
              help="Take the references as solid letters: an outline (hollow) reference otherwise gives an outline "
                   "font, and an inline or stencil one is refused.")
@click.option("--corner-radius", type=click.FloatRange(min=0.0), default=None,
              help="Round the font's convex corners to this radius, font units at a cap height of 700 (0: as the "
                   "model draws them) [default: read from the references: square corners stay square, round "
                   "ones are rounded, a pixel face's glyphs are drawn on its grid of pixels].")
@click.option("--weights", type=IntList(), default=None, metavar="W,W,...",
              help="A family: one font a weight (100-900, e.g. 300,400,700), written into the folder -o as "
                   "Family-Light.ttf ...; the reference's own weight is read from the training fonts nearest it.")
@click.option("--variable", is_flag=True,
              help="With --weights: one variable font (axis wght over the weights, its default the reference's "
                   "weight) with its designspace and UFO masters, instead of a font a weight.")
@tolerance_opt
@no_tidy
@no_hint
@ufo_curves
@no_kern
@no_unicase
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also write the report as JSON here: files, timings, and every training font the output leans on "
                   "(file, family, license, weight).")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="CPUs to use: torch threads for one font; with --each, fonts made at once, each in a worker "
                   "of about 0.5 GB [default: the CPUs this process may use; with --each, one worker per 60 "
                   "glyphs to make, at most one a CPU].")
@each_options("reference image (or subfolder of references of one style)")
@force
@click.pass_obj
def style_transfer(obj, refs, output, fmt, family, style, ref_char, chars, refine, svg_dir, curves_out, preview,
                   checkpoint, as_solid, corner_radius, weights, variable, tolerance, no_tidy, no_hint, ufo_curves, no_kern,
                   no_unicase, json_out, jobs, each,
                   shard, summary, fail_fast, force):
    """One glyph image (or a few of one font) -> a whole font in its style.

    With --each REFS_DIR, every reference image of REFS_DIR (or subfolder of references of one style)
    becomes OUTDIR/<name>.ttf."""
    from .outlines.fit import OutlineWorkers, PARALLEL_MIN_GLYPHS

    refuse_with_each(each, {"REFS": refs, "--svg-dir": svg_dir, "--curves": curves_out, "--preview": preview,
                            "--json": json_out, "--shard": shard, "--summary": summary, "--weights": weights})
    if weights is not None:
        _check_weights(weights, style, {"--svg-dir": svg_dir, "--curves": curves_out, "--preview": preview})
    if variable and (weights is None or len(weights) < 2):
        raise click.UsageError("--variable needs --weights with two weights or more (the axis' ends)")
    if variable and fmt not in (None, "ttf"):
        raise click.UsageError("--variable writes a TrueType variable font (and UFO masters): leave out --format")
    if ref_char is not None and len(ref_char) != 1:
        fail("--char names the letter of a single reference image (one character)")
    from .jobs.transfer_job import StyleTransferJob

    job = StyleTransferJob(refs=tuple(unique_paths(refs)), output=output, fmt=fmt or "ttf", family=family, style=style,
                           ref_char=ref_char, chars=chars, refine_steps=refine, svg_dir=svg_dir, curves=curves_out,
                           preview=preview, checkpoint=checkpoint, settings=_outline_settings(tolerance, no_tidy),
                           kern=not no_kern, hint=not no_hint, as_solid=as_solid, corner_radius=corner_radius,
                           weights=weights, variable=variable, report_json=json_out, unicase=not no_unicase,
                           force=force, ufo_curves=ufo_curves)
    if each is not None:
        from .jobs.each import TransferEach

        if output.suffix.lower() in (".ttf", ".otf", ".woff2") or output.is_file():
            raise click.UsageError(f"-o {output}: with --each, -o names the folder for the fonts")
        run_each(obj, each, output, TransferEach(job), jobs, force, fail_fast, shard, summary)
        return
    if not refs:
        raise click.UsageError("give the reference image(s), or --each REFS_DIR for a batch of fonts")
    fmt = fmt or ("ttf" if weights else output.suffix.lower().lstrip("."))
    if fmt not in ("ttf", "otf", "woff2", "ufo"):
        fail(f"{output}: unknown font type {output.suffix!r} (use .ttf, .otf, .woff2 or .ufo, or --format)")
    if weights and output.suffix.lower() in (".ttf", ".otf", ".woff2"):
        raise click.UsageError(f"-o {output}: with --weights, -o names the folder for the family's fonts")
    if ref_char is not None and (len(refs) != 1 or len(ref_char) != 1):
        fail("--char names the letter of a single reference image (one character)")
    if fail_fast:
        raise click.UsageError("--fail-fast goes with --each (a batch of fonts)")
    # the outline workers start first: they import the back end while torch and the model load
    from .jobs.terminal import TerminalProgress
    from .models.config import ALNUM

    progress = TerminalProgress(obj)
    progress.stage("starting")
    with OutlineWorkers(None if len(chars or ALNUM) >= PARALLEL_MIN_GLYPHS else 1) as workers, closing(progress):
        from .jobs.transfer import run_style_transfer
        from .models.inference import use_threads

        use_threads(jobs)  # the CPUs this process may use, as vectorize
        report = run_style_transfer(replace(job, fmt=fmt), log=obj.info, warn=obj.warn, workers=workers,
                                    progress=progress)
    if weights:
        obj.info(f"wrote {', '.join(map(str, report.written))} ({plural(report.glyphs, 'glyph')}) in "
                 f"{sum(report.timings.values()):.2f} s")
    else:
        obj.info(f"wrote {output} ({plural(report.glyphs, 'glyph')}) in {sum(report.timings.values()):.2f} s")
    for extra in (svg_dir, curves_out, preview):
        if extra is not None:
            obj.info(f"wrote {extra}")
    if report.leans_on:  # provenance: a design sold as new should know what it was retrieved from
        obj.info(report.leans_on_line())
    obj.debug("stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in report.timings.items()))


@main.command()
@click.argument("image_a", type=in_path)
@click.argument("image_b", type=in_path)
@click.option("--steps", type=click.IntRange(min=2, max=MAX_FRAMES), default=8, show_default=True,
              help="Frames, ends included (with --variable: named instances).")
@click.option("--size", type=click.IntRange(min=16, max=4096), default=128, show_default=True,
              help="Side of each frame in pixels.")
@output_file
@click.option("--svg-dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Also write one SVG per frame here.")
@click.option("--variable", is_flag=True,
              help="Write a variable font (-o ab.ttf) between the two references' whole fonts (each as style-transfer "
                   "makes it), on one axis BLND from 0 (A) to 100 (B), with --steps named instances.")
@checkpoint
@no_tidy
@force
@click.pass_obj
def interpolate(obj, image_a, image_b, steps, size, output, svg_dir, variable, checkpoint, no_tidy, force):
    """Linear interpolation between the latents of two glyph images, as a strip (or, --variable, a
    variable font between the two references' styles; then --checkpoint names the transfer model that
    draws both fonts)."""
    from .models.inference import interpolate as walk
    from .jobs.frames import write_frames

    if variable:
        if output.suffix.lower() != ".ttf":
            raise click.UsageError(f"-o {output}: --variable writes a variable TrueType font (.ttf)")
        if svg_dir is not None:
            raise click.UsageError("--svg-dir does not go with --variable")
        if click.get_current_context().get_parameter_source("size") is not click.core.ParameterSource.DEFAULT:
            raise click.UsageError("--size sets the strip's frames; a variable font has no pixel size")
        from .jobs.transfer import run_style_blend

        # --checkpoint: the transfer model that draws the two references' fonts (default: the shipped one)
        report = run_style_blend((image_a, image_b), output, steps, _outline_settings(None, no_tidy),
                                 checkpoint=checkpoint, force=force, log=obj.info)
        obj.info(f"wrote {output} ({plural(report.glyphs, 'glyph')}, axis BLND with {steps} instances)")
        return
    png_output(output)
    if steps * size * size > MAX_STRIP_PIXELS:
        raise click.UsageError(f"--steps {steps} --size {size}: a strip of {steps * size * size / 1e6:.0f} million "
                               f"pixels; at most {MAX_STRIP_PIXELS // 1_000_000} million (fewer steps or a smaller size)")
    check_output(output, force)
    model = _load_model(checkpoint)
    written = write_frames(walk(model, _load_image(image_a), _load_image(image_b), steps), output, size, svg_dir, force,
                           _outline_settings(None, no_tidy))
    obj.info(f"wrote {output} ({steps} frames)" + (f" and {plural(len(written) - 1, 'SVG')} into {svg_dir}" if svg_dir else ""))


@main.command()
@click.argument("image", type=in_path)
@output_file
@click.option("--size", type=click.IntRange(min=16, max=2048), default=128, show_default=True,
              help="Side of each panel in pixels.")
@checkpoint
@refine_opt(DEFAULT_REFINE_STEPS)
@force
@click.pass_obj
def explain(obj, image, output, size, checkpoint, refine, force):
    """Show the input, the reconstruction and each primitive on its own."""
    png_output(output)
    from .jobs.figures import explain_sheet
    from .shapes.raster import save_png

    check_output(output, force)
    model = _load_model(checkpoint)
    img = _load_image(image)
    P = _curves_of(model, img, refine)
    save_png(explain_sheet(img, P, size), output)
    obj.info(f"wrote {output}")


@main.group()
def evaluate():
    """Measure models against datasets."""


@evaluate.command("recon")
@click.option("--data", type=in_path, required=True, help="Dataset (.npz) at the model's size, e.g. val.npz.")
@click.option("--hires", type=in_path, default=None,
              help="The same fonts at a higher size (e.g. 256) for vector IoU against the true outline.")
@checkpoint
@click.option("--glyphs", type=click.IntRange(min=1), default=520, show_default=True,
              help="Glyphs to score (a fixed, seeded sample).")
@refine_opt(0)
@click.option("--potrace", "with_potrace", is_flag=True, help="Also score potrace (needs potracer).")
@click.option("--vae", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also score a VAE baseline checkpoint on the same glyphs.")
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the metrics as JSON here.")
@force
@click.pass_obj
def evaluate_recon(obj, data, hires, checkpoint, glyphs, refine, with_potrace, vae, json_out, force):
    """SSIM and L1 of the model raster and of the exported vectors; IoU against potrace."""
    if json_out is not None:
        check_output(json_out, force)
    from .learning.dataset import load_dataset
    from .learning.evaluate import evaluate_reconstruction

    ds = load_dataset(data)
    hi = load_dataset(hires) if hires else None
    model = _load_model(checkpoint)
    from .learning.evaluate import evaluate_vae
    from .models.vae import VAE
    from .models.checkpoint import load_checkpoint

    metrics = evaluate_reconstruction(model, ds, hi, glyphs, refine, with_potrace)
    if vae is not None:
        metrics["vae"] = evaluate_vae(load_checkpoint(vae, VAE)[0], ds, glyphs)
    emit_json(metrics, json_out)


@evaluate.command("transfer")
@click.option("--data", type=in_path, required=True, help="Validation dataset with the model's characters.")
@click.option("--train", "train_data", type=in_path, default=None,
              help="Training dataset: adds the training-free rows (retrieval, latent kNN + offset, oracle).")
@click.option("--checkpoint", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Transfer checkpoint (default: the shipped one).")
@click.option("--recon", "recon_ckpt", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Reconstruction checkpoint of the latent kNN + offset row (default: the shipped one).")
@click.option("--fonts", type=click.IntRange(min=1), default=60, show_default=True, help="Fonts (a seeded sample).")
@click.option("--refine", "refine_steps", type=IntList(), default="0", show_default=True,
              help="Style refinement steps, comma-separated (e.g. 0,20,80).")
@click.option("--vector-fonts", type=click.IntRange(min=0), default=10, show_default=True,
              help="Fonts whose written outlines are also scored (slower).")
@click.option("--lpips", "lpips_files", type=click.Path(dir_okay=False, path_type=Path), nargs=2, default=None,
              metavar="ALEXNET LIN",
              help="Also score LPIPS, given torchvision's AlexNet weights and the LPIPS linear layers (alex.pth); "
                   "nothing is downloaded.")
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None)
@force
@click.pass_obj
def evaluate_transfer_cmd(obj, data, train_data, checkpoint, recon_ckpt, fonts, refine_steps, vector_fonts,
                          lpips_files, json_out, force):
    """One-shot transfer scores (SSIM, L1) beside the rows a user gets without a trained transfer model."""
    if json_out is not None:
        check_output(json_out, force)
    from .learning.dataset import load_dataset
    from .learning.evaluate import evaluate_transfer
    from .models.inference import TRANSFER_KINDS
    from .models.recon import ReconModel
    from .models.checkpoint import load_checkpoint
    from .models.inference import default_checkpoint, default_transfer_checkpoint

    steps = tuple(refine_steps)
    perceptual = None
    if lpips_files:
        from .learning.lpips import LPIPS

        perceptual = LPIPS.from_files(*lpips_files)
    model = load_checkpoint(checkpoint or default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    recon = load_checkpoint(recon_ckpt or default_checkpoint(), ReconModel)[0]
    val = load_dataset(data)
    train = load_dataset(train_data) if train_data else None
    metrics = evaluate_transfer(model, val, train, recon, fonts, steps, vector_fonts=vector_fonts,
                                perceptual=perceptual)
    emit_json(metrics, json_out)


@evaluate.command("topology")
@click.option("--data", type=in_path, required=True, help="Validation dataset with the model's characters.")
@click.option("--checkpoint", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Transfer checkpoint (default: the shipped one).")
@click.option("--fonts", type=click.IntRange(min=1), default=30, show_default=True,
              help="Fonts (evaluate transfer's seeded sample and reference capitals).")
@click.option("--json", "json_out", type=click.Path(dir_okay=False, path_type=Path), default=None)
@force
@click.pass_obj
def evaluate_topology_cmd(obj, data, checkpoint, fonts, json_out, force):
    """Whole letters: glyphs written with more pieces or fewer counters than the true font's, font by font."""
    if json_out is not None:
        check_output(json_out, force)
    from .learning.dataset import load_dataset
    from .learning.evaluate import evaluate_topology
    from .models.checkpoint import load_checkpoint
    from .models.inference import TRANSFER_KINDS, default_transfer_checkpoint

    model = load_checkpoint(checkpoint or default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    emit_json(evaluate_topology(model, load_dataset(data), fonts), json_out)


if __name__ == "__main__":  # pragma: no cover
    main()
