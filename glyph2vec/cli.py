"""The ``glyph2vec`` command line: a thin shell over the library. Each command builds its job
(:mod:`glyph2vec.jobs.commands`) from its options (:mod:`glyph2vec.options`, each defined once) and runs it;
the checks and the work are the job's, the messages the console's (:class:`glyph2vec.jobs.terminal.Console`).
Only the entry point and the tests import it.

It starts fast: importing it imports click and torch-free modules only, so ``--version`` and every
``--help`` answer without torch; each job imports what it runs."""

from __future__ import annotations

import sys

import click

from . import __version__
from . import options as o
from .files import unique_paths
from .jobs import commands as c
from .jobs.terminal import Console
from .jobs.transfer_job import StyleTransferJob
from .jobs.vectorize_job import VectorizeJob
from .limits import MAX_FRAME_SIDE, MAX_FRAMES, MAX_SAMPLE_SIDE
from .outlines.policy import OutlineSettings


class Shell(click.Group):
    """The command group; every user error (:class:`Glyph2vecError`) becomes one line and exit status 1
    here, once for all commands (an :class:`OptionError` a usage error, 2; ``--debug`` shows the traceback)."""

    def invoke(self, ctx):
        from .errors import Glyph2vecError, OptionError, one_line, os_error_line
        from .interrupts import exit_status, stops_raised

        try:
            with stops_raised():  # SIGTERM and SIGHUP end a command as Ctrl-C does
                return super().invoke(ctx)
        except OptionError as exc:
            if ctx.obj is not None and ctx.obj.traceback:
                raise
            raise click.UsageError(one_line(str(exc))) from None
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
    ctx.obj = Console(0 if quiet else 1 + verbose, debug)


def settings(tolerance=None, no_tidy=False) -> OutlineSettings:
    return OutlineSettings.chosen(tolerance, tidy=not no_tidy)


# --------------------------------------------------------------------------- curves files


@main.command()
@click.argument("curves_file", type=o.in_path)
@o.size
@click.option("--char", default=None, help="Character to render (default: the first in the file).")
@o.output_file
@o.force
@click.pass_obj
def render(ui, curves_file, size, char, output, force):
    """Render one glyph of a curves file to a PNG at any size."""
    ui.run(c.RenderJob(curves_file, output, size, char, force))


@main.command()
@click.argument("curves_file", type=o.in_path)
@o.output_any
@click.option("--family", default=None, callback=o.font_name,
              help=f"Font family name [default: a UFO's own, else {c.DEFAULT_FAMILY}].")
@click.option("--style", default=None, callback=o.font_name,
              help=f"Font style name [default: a UFO's own, else {c.DEFAULT_STYLE}].")
@click.option("--now", "stamp_now", is_flag=True,
              help="Stamp head.created/modified with the current time (default: a fixed date, reproducible bytes).")
@o.outlines
@o.force
@click.pass_obj
def export(ui, curves_file, output, family, style, stamp_now, tolerance, no_tidy, no_hint, ufo_curves, no_kern,
           no_unicase, force):
    """Export a curves file, or a UFO (a designer's edited source), as a font (.ttf .otf .woff2 .ufo)
    or SVGs into a directory. A UFO's own kerning is kept (else it is computed from the outlines)."""
    ui.run(c.ExportJob(curves_file, output, family, style, stamp_now, settings(tolerance, no_tidy), not no_hint,
                          ufo_curves, not no_kern, not no_unicase, force))


# --------------------------------------------------------------------------- datasets and training


@main.group()
def dataset():
    """Build and inspect glyph image datasets from font files."""


@dataset.command("build")
@click.argument("inputs", nargs=-1, required=True, type=o.in_path)
@o.output_file
@o.option("--chars", type=o.CHARS, default=c.DatasetBuildJob.chars,
          help="Characters to render: a set (upper, lower, digits, alnum = A-Z a-z 0-9; join with +) "
               "or the characters themselves.")
@o.option("--size", type=click.IntRange(min=8, max=MAX_SAMPLE_SIDE), default=c.DatasetBuildJob.size,
          help="Image side.")
@click.option("--jobs", type=click.IntRange(min=1), default=None, help="Worker processes (default: all cores).")
@o.force
@click.pass_obj
def dataset_build(ui, inputs, output, chars, size, jobs, force):
    """Render glyph images from fonts, folders of fonts or list files."""
    ui.run(c.DatasetBuildJob(inputs, output, chars, size, jobs, force))


@dataset.command("show")
@click.argument("data", type=o.in_path)
@o.output_file
@o.option("--fonts", type=click.IntRange(min=1), default=c.DatasetShowJob.fonts, help="Rows (fonts) to show.")
@o.force
@click.pass_obj
def dataset_show(ui, data, output, fonts, force):
    """Contact sheet of a dataset: one row per font."""
    ui.run(c.DatasetShowJob(data, output, fonts, force))


@main.group()
def train():
    """Train models."""


@train.command("recon")
@o.training
@o.field(c.ReconModel.field, "Training field: exact min/max through a sigmoid, the same as a distance in "
                                "pixels, or the paper's relaxed sum.")
@click.option("--lines-only", is_flag=True, help="Ablation: straight lines only.")
@o.option("--tau", "tau", type=(float, float), default=c.ReconModel.tau, metavar="START END",
          help="Smooth max/min temperature of the distance field (field units), annealed from START to "
               "END over the first 60%% of the steps, hard afterwards.")
@o.option("--pixels", type=click.IntRange(min=0), default=c.ReconModel.pixels,
          help="Pixels sampled per step for the loss (0: all).")
@o.option("--revive", type=click.FloatRange(min=0.0, max=1.0), default=c.ReconModel.revive,
          help="At the start, primitives owning less than this share of the ink become copies of used ones.")
@click.option("--target", type=o.in_path, default=None,
              help="The training fonts rendered at a higher --size (same fonts and chars as --data): "
                   "the loss compares the field with its pixels.")
@click.pass_obj
def train_recon(ui, field, lines_only, tau, pixels, revive, target, **kw):
    """Train the reconstruction model (image -> curves)."""
    ui.run(c.TrainJob(c.ReconModel(field, lines_only, tau, pixels, revive), target=target, **kw))


@train.command("vae")
@o.training
@o.option("--beta", type=float, default=c.VAEModel.beta, help="KL weight against per-pixel L2.")
@click.pass_obj
def train_vae(ui, beta, **kw):
    """Train the VAE baseline on the same data."""
    ui.run(c.TrainJob(c.VAEModel(beta), **kw))


@train.command("transfer")
@o.training
@click.option("--recon", "warm", type=o.file_in, default=None,
              help="Start E_I and M_param from this reconstruction checkpoint (same --width/--blocks/--field); "
                   "its recorded cost counts toward the run's totals.")
@o.field(c.TransferModel.field, "Training field (the paper's relaxed field collapsed here; see "
                                   "TRAINING_NOTES.md).")
@click.option("--lines-only", is_flag=True, help="Ablation: straight lines instead of curves.")
@click.option("--no-classifier", is_flag=True, help="Ablation: no auxiliary character classifier.")
@click.option("--no-disentangle", is_flag=True,
              help="Ablation: style and content images stacked as channels into one encoder.")
@o.option("--pixels", type=click.IntRange(min=0), default=c.TransferModel.pixels,
          help="Pixels sampled per step for L_rec (0: all).")
@o.option("--content-font", default=c.TransferModel.content_font,
          help="File name of the content font in --data (its glyphs are the content references).")
@click.option("--frozen-base", is_flag=True,
              help="Keep E_I and M_param as --recon gives them and train in its latent space (codes computed once).")
@o.option("--latent-pretrain", type=click.IntRange(min=0), default=c.TransferModel.latent_pretrain,
          help="With --frozen-base: steps of M_sep/M_merge on the latent terms alone before the full loss.")
@click.pass_obj
def train_transfer(ui, warm, field, lines_only, no_classifier, no_disentangle, pixels, content_font, frozen_base,
                   latent_pretrain, **kw):
    """Train the one-shot style-transfer model (disentangled encoder + character classifier)."""
    ui.run(c.TrainJob(c.TransferModel(warm, field, lines_only, not no_classifier, not no_disentangle, pixels,
                                            content_font, frozen_base, latent_pretrain), **kw))


@train.command("latent")
@o.training
@click.option("--base", "warm", type=o.file_in, default=None,
              help="E_I and M_param (frozen) and the classifier from this checkpoint: a disentangled transfer "
                   "model's or a reconstruction model's [default: the shipped transfer.pt].")
@o.option("--neighbours", type=click.IntRange(min=1), default=o.LATENT.neighbours,
          help="Training fonts retrieved per reference (kNN + offset, the answer the model corrects).")
@o.option("--mlp-width", type=click.IntRange(min=8), default=o.LATENT.width, help="Hidden width of the correction MLP.")
@o.option("--mlp-layers", type=click.IntRange(min=1), default=o.LATENT.layers,
          help="Hidden layers of the correction MLP.")
@o.option("--bank-dims", type=click.IntRange(min=1), default=o.LATENT.bank_dims,
          help="Principal components of the training codes kept in the model's bank.")
@o.option("--lambda-image", type=click.FloatRange(min=0.0), default=o.LATENT.lambda_image,
          help="Weight of the decoded prediction's L_rec against the target glyph (a fine-tune after the codes, "
               "e.g. with --init).")
@o.option("--pixels", type=click.IntRange(min=0), default=c.LatentModel.pixels,
          help="Pixels sampled per step for that L_rec (0: all).")
@click.pass_obj
def train_latent(ui, warm, neighbours, mlp_width, mlp_layers, bank_dims, lambda_image, pixels, **kw):
    """Train the latent transfer model: retrieval of training fonts by the reference's code, then a learned
    correction, trained on the training glyphs' codes (computed once) -- minutes on a CPU."""
    ui.run(c.TrainJob(c.LatentModel(warm, neighbours, mlp_width, mlp_layers, bank_dims, lambda_image, pixels),
                         **kw))


# --------------------------------------------------------------------------- a model's figures


@main.command()
@click.argument("image", type=o.in_path)
@o.size
@o.output_file
@o.checkpoint
@o.refine(c.ReconstructJob.refine_steps)
@o.no_tidy
@o.force
@click.pass_obj
def reconstruct(ui, image, size, output, checkpoint, refine, no_tidy, force):
    """Reconstruct a glyph image at any resolution (e.g. 64x64 in, 2048x2048 out), rendered from the
    outline a font gets from the curves (the decoder's seams smoothed away, the outline tidied)."""
    ui.run(c.ReconstructJob(image, output, size, checkpoint, refine, force, settings(no_tidy=no_tidy)))


@main.command()
@click.argument("image", type=o.in_path)
@o.output_file
@o.option("--size", type=click.IntRange(min=16, max=MAX_SAMPLE_SIDE), default=c.ExplainJob.size,
          help="Side of each panel in pixels.")
@o.checkpoint
@o.refine(c.ExplainJob.refine_steps)
@o.force
@click.pass_obj
def explain(ui, image, output, size, checkpoint, refine, force):
    """Show the input, the reconstruction and each primitive on its own."""
    ui.run(c.ExplainJob(image, output, size, checkpoint, refine, force))


@main.command()
@click.argument("image_a", type=o.in_path)
@click.argument("image_b", type=o.in_path)
@o.option("--steps", type=click.IntRange(min=2, max=MAX_FRAMES), default=c.InterpolateJob.steps,
          help="Frames, ends included (with --variable: named instances).")
@click.option("--size", type=click.IntRange(min=16, max=MAX_FRAME_SIDE), default=None,
              show_default=str(c.PANEL_SIDE), help="Side of each frame in pixels.")
@o.output_file
@click.option("--svg-dir", type=o.dir_out, default=None, help="Also write one SVG per frame here.")
@click.option("--variable", is_flag=True,
              help="Write a variable font (-o ab.ttf) between the two references' whole fonts (each as style-transfer "
                   "makes it), on one axis BLND from 0 (A) to 100 (B), with --steps named instances.")
@o.checkpoint
@o.no_tidy
@o.force
@click.pass_obj
def interpolate(ui, image_a, image_b, steps, size, output, svg_dir, variable, checkpoint, no_tidy, force):
    """Linear interpolation between the latents of two glyph images, as a strip (or, --variable, a
    variable font between the two references' styles; then --checkpoint names the transfer model that
    draws both fonts)."""
    ui.run(c.InterpolateJob(image_a, image_b, output, steps, size, svg_dir, variable, checkpoint,
                               settings(no_tidy=no_tidy), force))


# --------------------------------------------------------------------------- glyph images -> fonts


@main.command()
@click.argument("inputs", nargs=-1, type=o.in_path)
@o.output("Directory for the SVGs and the curves file (with --each: for the fonts).", "dir")
@click.option("--font", type=o.file_out, default=None,
              help="Also write a font (.ttf .otf .woff2, or a .ufo source) from images whose names name characters.")
@click.option("--format", "fmt", type=click.Choice(o.FONT_FORMATS), default=None,
              help="With --each: the fonts' format [default: ttf].")
@o.option("--family", default=VectorizeJob.family, callback=o.font_name,
          help="Font family name (with --each: followed by each font's name).")
@o.option("--style", default=VectorizeJob.style, callback=o.font_name, help="Font style name.")
@o.checkpoint
@o.refine(VectorizeJob.refine_steps)
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="CPUs to use: torch threads for one font; with --each, fonts converted at once, each in a "
                   "worker of about 0.5 GB [default: the CPUs this process may use; with --each, one worker "
                   "per 60 glyphs to make, at most one a CPU].")
@o.outlines
@click.option("--no-recognise", is_flag=True,
              help="Do not read the letter of images whose names name none (default: the shipped transfer "
                   "model's classifier reads it; confident readings join the font).")
@click.option("--no-follow", is_flag=True,
              help="Outline the model's curves as they are (default: the outline follows the image where the "
                   "curves do not, see BENCHMARKS.md).")
@click.option("--chars", "sheet_chars", type=o.ENTRIES, default=None,
              help="The letters of a sheet (one image of several glyphs) in reading order: rows top to bottom, "
                   "left to right; whitespace ignored; a set name (alnum, upper, lower, digits) works too; a "
                   "letter named again is its next sample (an alternate, cycled by calt), {fi} or f_i a ligature "
                   "[default: each glyph read by the classifier]. With --each: of every sheet.")
@click.option("--preview", type=o.file_out, default=None,
              help="With a sheet: also write a PNG of it with each found glyph boxed and labelled "
                   "(with --each, every sheet's is written as OUTDIR/<name>-preview.png).")
@click.option("--template", "template_pages", is_flag=True,
              help="Read the images as the pages of a filled `glyph2vec template` and refuse any that is not "
                   "(default: a page with the template's corner marks is read as one).")
@o.each("subfolder of glyph images or sheet image")
@o.force
@click.pass_obj
def vectorize(ui, inputs, output, font, fmt, family, style, checkpoint, refine, jobs, tolerance, no_tidy, no_hint,
              ufo_curves, no_kern, no_unicase, no_recognise, no_follow, sheet_chars, preview, template_pages, each,
              shard, summary, fail_fast, force):
    """Glyph images (files or folders) of one font -> one SVG each, a curves file and optionally a font.

    Images are read through the normalisation that `glyph2vec preprocess` shows; images named
    after characters (A.png, a.png, A_.png, U+0041.png, uni0041.png) share one scale. One image
    of several glyphs (a sheet of letters) is split into its glyphs, one scale and baseline a row.

    With --each ROOT, every subfolder and sheet image of ROOT is one font, written as
    OUTDIR/<name>.ttf with its SVGs in OUTDIR/<name>/."""
    job = VectorizeJob(inputs, output, font, fmt, family, style, checkpoint, refine, settings(tolerance, no_tidy),
                       not no_kern, not no_hint, ufo_curves, not no_unicase, not no_recognise, not no_follow,
                       sheet_chars, preview, template_pages, force)
    ui.run(c.VectorizeRun(job, c.Each(each, shard, summary, fail_fast), jobs))


@main.command()
@o.output("template.pdf (every page), or template.png / template.svg (one file a page: template-2.png ...).")
@o.option("--chars", type=o.ENTRIES, default=o.TEMPLATE.chars,
          help="The characters: set names (alnum, upper, lower, digits; joined by +), the characters "
               "themselves, or ligatures as {fi} or f_i.")
@o.option("--samples", type=click.IntRange(min=1, max=9), default=o.TEMPLATE.samples,
          help="Cells for each character; the second and later samples become alternates that the font "
               "cycles through (calt).")
@click.option("--ligatures", default=o.TEMPLATE.ligatures, metavar="'fi fl ...'",
          help="Ligatures, one cell each, space separated (f_i also works); the font sets them for their "
               "letters (liga).")
@o.option("--paper", type=click.Choice(o.PAPER_NAMES), default=o.TEMPLATE.paper)
@o.option("--cell", type=click.FloatRange(min=1.0), default=o.TEMPLATE.cell, help="Writing-area side of a cell, mm.")
@o.force
@click.pass_obj
def template(ui, output, chars, samples, ligatures, paper, cell, force):
    """A handwriting template to print: one labelled cell per character with guide lines, corner marks
    and a layout code. Fill it in, photograph or scan it, and `glyph2vec vectorize PAGE.jpg -o DIR
    --font f.ttf` reads it back (no --chars: the page names its cells)."""
    from .images.template import TemplateSpec

    ui.run(c.TemplateJob(output, TemplateSpec(chars, samples, ligatures, paper, cell), force))


@main.command()
@click.argument("inputs", nargs=-1, required=True, type=o.in_path)
@o.output("Directory for the normalised 64x64 images and contact.png.", "dir")
@o.fail_fast
@o.force
@click.pass_obj
def preprocess(ui, inputs, output, fail_fast, force):
    """Show exactly what the models see: every image normalised as vectorize and style-transfer read it."""
    ui.run(c.PreprocessJob(inputs, output, fail_fast, force))


@main.command()
@click.argument("font", type=o.file_out)
@o.output("specimen.png or specimen.html")
@click.option("--compare", type=o.file_out, default=None,
              help="A second font set under each line (e.g. the true font), labelled by its name.")
@click.option("--text", default=None, help="Text to set in place of the sample and the pangram (and in the "
                                           "waterfall).")
@o.force
@click.pass_obj
def specimen(ui, font, output, compare, text, force):
    """Set a font in text: the alphabet, "Hamburgefonstiv 0123456789" (or --text), a pangram and a waterfall
    (12-200 px). The characters the font lacks are named at the top (they are left out of the lines); a
    unicase font (capitals typed for lowercase) shows its alphabet once."""
    ui.run(c.SpecimenJob(font, output, compare, text, force))


@main.command("style-transfer")
@click.argument("refs", nargs=-1, type=o.in_path)
@o.output("Font to write (.ttf .otf .woff2, or .ufo: a source for font editors); with --each, the folder "
          "for the fonts.", "any")
@click.option("--format", "fmt", type=click.Choice(o.FONT_FORMATS), default=None,
              help="Font format [default: from the suffix of -o].")
@o.option("--family", default=StyleTransferJob.family, callback=o.font_name,
          help="Font family name (with --each: followed by each font's name).")
@o.option("--style", default=StyleTransferJob.style, callback=o.font_name, help="Font style name.")
@click.option("--char", "ref_char", default=None,
              help="The reference's letter (one reference; default: from its file name, else recognised).")
@click.option("--chars", type=o.CHARS, default=None,
              help="Characters to generate (a set name or the characters; default: the model's whole set).")
@click.option("--refine", type=click.IntRange(min=0), default=None,
              help="Style refinement steps [default: the measured default, see BENCHMARKS.md].")
@click.option("--svg-dir", type=o.dir_out, default=None, help="Also write one SVG per glyph here.")
@click.option("--curves", "curves_out", type=o.file_out, default=None, help="Also write the curves file here.")
@click.option("--preview", type=o.file_out, default=None,
              help="Also write a specimen PNG of the new font (alphabet and a sample line).")
@o.transfer_checkpoint
@click.option("--as-solid", is_flag=True,
              help="Take the references as solid letters: an outline (hollow) reference otherwise gives an outline "
                   "font, and an inline or stencil one is refused.")
@click.option("--corner-radius", type=click.FloatRange(min=0.0), default=None,
              help="Round the font's convex corners to this radius, font units at a cap height of 700 (0: as the "
                   "model draws them) [default: read from the references: square corners stay square, round "
                   "ones are rounded, a pixel face's glyphs are drawn on its grid of pixels].")
@click.option("--weights", type=o.IntList(), default=None, metavar="W,W,...",
              help="A family: one font a weight (100-900, e.g. 300,400,700), written into the folder -o as "
                   "Family-Light.ttf ...; the reference's own weight is read from the training fonts nearest it.")
@click.option("--variable", is_flag=True,
              help="With --weights: one variable font (axis wght over the weights, its default the reference's "
                   "weight) with its designspace and UFO masters, instead of a font a weight.")
@o.outlines
@click.option("--json", "json_out", type=o.file_out, default=None,
              help="Also write the report as JSON here: files, timings, and every training font the output leans on "
                   "(file, family, license, weight).")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="CPUs to use: torch threads for one font; with --each, fonts made at once, each in a worker "
                   "of about 0.5 GB [default: the CPUs this process may use; with --each, one worker per 60 "
                   "glyphs to make, at most one a CPU].")
@o.each("reference image (or subfolder of references of one style)")
@o.force
@click.pass_obj
def style_transfer(ui, refs, output, fmt, family, style, ref_char, chars, refine, svg_dir, curves_out, preview,
                   checkpoint, as_solid, corner_radius, weights, variable, tolerance, no_tidy, no_hint, ufo_curves,
                   no_kern, no_unicase, json_out, jobs, each, shard, summary, fail_fast, force):
    """One glyph image (or a few of one font) -> a whole font in its style.

    With --each REFS_DIR, every reference image of REFS_DIR (or subfolder of references of one style)
    becomes OUTDIR/<name>.ttf."""
    job = StyleTransferJob(refs=tuple(unique_paths(refs)), output=output, fmt=fmt, family=family, style=style,
                           ref_char=ref_char, chars=chars, refine_steps=refine, svg_dir=svg_dir, curves=curves_out,
                           preview=preview, checkpoint=checkpoint, settings=settings(tolerance, no_tidy),
                           kern=not no_kern, hint=not no_hint, as_solid=as_solid, corner_radius=corner_radius,
                           weights=weights, variable=variable, report_json=json_out, unicase=not no_unicase,
                           force=force, ufo_curves=ufo_curves)
    ui.run(c.StyleTransferRun(job, c.Each(each, shard, summary, fail_fast), jobs))


# --------------------------------------------------------------------------- evaluation


@main.group()
def evaluate():
    """Measure models against datasets."""


@evaluate.command("recon")
@click.option("--data", type=o.in_path, required=True, help="Dataset (.npz) at the model's size, e.g. val.npz.")
@click.option("--hires", type=o.in_path, default=None,
              help="The same fonts at a higher size (e.g. 256) for vector IoU against the true outline.")
@o.checkpoint
@o.option("--glyphs", type=click.IntRange(min=1), default=c.EvaluateReconJob.glyphs,
          help="Glyphs to score (a fixed, seeded sample).")
@o.refine(c.EvaluateReconJob.refine_steps)
@click.option("--potrace", "with_potrace", is_flag=True, help="Also score potrace (needs potracer).")
@click.option("--vae", type=o.file_out, default=None, help="Also score a VAE baseline checkpoint on the same glyphs.")
@o.json_out
@o.force
@click.pass_obj
def evaluate_recon(ui, data, hires, checkpoint, glyphs, refine, with_potrace, vae, json_out, force):
    """SSIM and L1 of the model raster and of the exported vectors; IoU against potrace."""
    ui.run(c.EvaluateReconJob(data, hires, checkpoint, glyphs, refine, with_potrace, vae, json_out, force))


@evaluate.command("transfer")
@click.option("--data", type=o.in_path, required=True, help="Validation dataset with the model's characters.")
@click.option("--train", "train_data", type=o.in_path, default=None,
              help="Training dataset: adds the training-free rows (retrieval, latent kNN + offset, oracle).")
@o.transfer_checkpoint
@click.option("--recon", "recon_ckpt", type=o.file_out, default=None,
              help="Reconstruction checkpoint of the latent kNN + offset row (default: the shipped one).")
@o.option("--fonts", type=click.IntRange(min=1), default=c.EvaluateTransferJob.fonts,
          help="Fonts (a seeded sample).")
@o.option("--refine", "refine_steps", type=o.IntList(), default=",".join(map(str, c.EvaluateTransferJob.refine_steps)),
          help="Style refinement steps, comma-separated (e.g. 0,20,80).")
@o.option("--vector-fonts", type=click.IntRange(min=0), default=c.EvaluateTransferJob.vector_fonts,
          help="Fonts whose written outlines are also scored (slower).")
@click.option("--lpips", "lpips_files", type=o.file_out, nargs=2, default=None, metavar="ALEXNET LIN",
              help="Also score LPIPS, given torchvision's AlexNet weights and the LPIPS linear layers (alex.pth); "
                   "nothing is downloaded.")
@o.json_out
@o.force
@click.pass_obj
def evaluate_transfer_cmd(ui, data, train_data, checkpoint, recon_ckpt, fonts, refine_steps, vector_fonts,
                          lpips_files, json_out, force):
    """One-shot transfer scores (SSIM, L1) beside the rows a user gets without a trained transfer model."""
    ui.run(c.EvaluateTransferJob(data, train_data, checkpoint, recon_ckpt, fonts, refine_steps, vector_fonts,
                                    lpips_files, json_out, force))


@evaluate.command("topology")
@click.option("--data", type=o.in_path, required=True, help="Validation dataset with the model's characters.")
@o.transfer_checkpoint
@o.option("--fonts", type=click.IntRange(min=1), default=c.EvaluateTopologyJob.fonts,
          help="Fonts (evaluate transfer's seeded sample and reference capitals).")
@o.json_out
@o.force
@click.pass_obj
def evaluate_topology_cmd(ui, data, checkpoint, fonts, json_out, force):
    """Whole letters: glyphs written with more pieces or fewer counters than the true font's, font by font."""
    ui.run(c.EvaluateTopologyJob(data, checkpoint, fonts, json_out, force))


if __name__ == "__main__":  # pragma: no cover
    main()
