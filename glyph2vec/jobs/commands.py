"""What each command of the command line is asked to do, as one frozen value a command builds from its
options (its fields' defaults are the options' defaults), with the job's checks and orchestration in its
``run(ui)``: ``ui`` is the command line's :class:`glyph2vec.jobs.terminal.Console` (its messages and
progress); ``run`` gives the exit status (0, or 1 when some input failed). Importing this module imports
no torch: each ``run`` imports what it runs. ``vectorize`` and ``style-transfer``, which also batch, are
:class:`VectorizeJob` and :class:`glyph2vec.jobs.transfer_job.StyleTransferJob`; a batch is :class:`Each`."""

from __future__ import annotations

import time
from contextlib import closing
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import InputError, OptionError, plural
from ..files import check_writable, refuse_inputs_as_outputs
from ..outlines.policy import OutlineSettings

#: The side of a rendered or reconstructed glyph image, pixels.
IMAGE_SIDE = 2048
#: The side of each panel of a strip or an explain sheet, pixels.
PANEL_SIDE = 128
#: Refinement steps that reconstruct and explain run unless told otherwise (vectorize runs none: its
#: outline follows the image; see BENCHMARKS.md "Measured choices").
REFINE_STEPS = 20
#: The names of a font written from a curves file (a UFO keeps its own).
DEFAULT_FAMILY, DEFAULT_STYLE = "Glyph2vec", "Regular"


def check_png_name(output: Path) -> None:
    """A PNG's ``-o`` names a .png file (the format is PNG whatever the name, so the name must say so)."""
    if Path(output).suffix.lower() != ".png":
        raise OptionError(f"-o {output}: writes a PNG image; give a name ending in .png")


def _curves(path: Path):
    """A curves file with at least one glyph."""
    from ..shapes.curves import load_curves

    curves = load_curves(path)
    if not curves.glyphs:
        raise InputError(f"{path}: the file has no glyphs")
    return curves


def _model(checkpoint: Path | None):
    from .vectorize import recon_model

    return recon_model(checkpoint)


def _image(path: Path):
    from ..images.normalize import load_glyph_image

    return load_glyph_image(path)


def write_json(ui, metrics: dict, path: Path | None) -> int:
    """Print the metrics as JSON, and write them to ``path`` too when given (checked before the work)."""
    import json

    from ..files import write_atomic

    text = json.dumps(metrics, indent=1)
    ui.out(text)
    if path:
        write_atomic(path, text + "\n")
    return 0


def report_failures(ui, report) -> int:
    """Each input that failed, one line in the one error form (``Error: <file>: <problem>``): the exit status."""
    for line in report.failures:
        ui.error(line)
    return 1 if report.failures else 0


# --------------------------------------------------------------------------- curves files and figures


@dataclass(frozen=True)
class RenderJob:
    curves_file: Path
    output: Path  # a .png
    size: int = IMAGE_SIDE  # pixels a side
    char: str | None = None  # the glyph (None: the first in the file)
    force: bool = False

    def run(self, ui) -> int:
        check_png_name(self.output)
        from ..shapes.raster import render, save_png

        curves = _curves(self.curves_file)
        char = self.char if self.char is not None else sorted(curves.glyphs)[0]
        if char not in curves.glyphs:
            raise InputError(f"{self.curves_file}: no glyph for {char!r} (has {''.join(sorted(curves.glyphs))})")
        check_writable(self.output, self.force)
        t = time.time()
        save_png(render(curves.glyphs[char], self.size), self.output)
        ui.info(f"wrote {self.output} ({self.size}x{self.size}, {time.time() - t:.2f} s)")
        return 0


@dataclass(frozen=True)
class ExportJob:
    source: Path  # a curves file, or a UFO (its own names and kerning kept)
    output: Path  # a font (.ttf .otf .woff2 .ufo) or a folder of SVGs
    family: str | None = None  # None: a UFO's own, else DEFAULT_FAMILY
    style: str | None = None
    stamp_now: bool = False  # head.created/modified now (default: a fixed date, reproducible bytes)
    settings: OutlineSettings = OutlineSettings()
    hint: bool = True
    ufo_curves: str = "quadratic"
    kern: bool = True
    unicase: bool = True
    force: bool = False

    def run(self, ui) -> int:
        from ..fonts.build import FIXED_TIMESTAMP
        from .export import export, export_outlines

        stamp = None if self.stamp_now else FIXED_TIMESTAMP
        common = dict(timestamp=stamp, kern=self.kern, ufo_curves=self.ufo_curves, hint=self.hint,
                      unicase=self.unicase, force=self.force)
        if self.source.suffix.lower() == ".ufo":
            from ..fonts.ufo import read_ufo

            ufo = read_ufo(self.source)
            written = export_outlines(ufo.outlines, self.output, family=self.family or ufo.family or DEFAULT_FAMILY,
                                      style=self.style or ufo.style or DEFAULT_STYLE, pairs=ufo.pairs,
                                      source={"ufo": self.source}, **common)
        else:
            written = export(_curves(self.source), self.output, family=self.family or DEFAULT_FAMILY,
                             style=self.style or DEFAULT_STYLE, settings=self.settings, **common)
        ui.info(f"wrote {plural(len(written), 'file')} to {self.output}")
        return 0


@dataclass(frozen=True)
class FigureJob:
    """A figure of what the reconstruction model makes of one glyph image, written as a PNG."""

    image: Path
    output: Path  # a .png
    size: int = IMAGE_SIDE  # pixels a side (explain: each panel's)
    checkpoint: Path | None = None  # reconstruction checkpoint (None: the shipped one)
    refine_steps: int = REFINE_STEPS
    force: bool = False

    def run(self, ui) -> int:
        check_png_name(self.output)
        from ..shapes.raster import save_png

        check_writable(self.output, self.force)
        save_png(self.figure(_model(self.checkpoint), _image(self.image)), self.output)
        ui.info(f"wrote {self.output}" + (f" ({self.size}x{self.size})" if isinstance(self, ReconstructJob) else ""))
        return 0


@dataclass(frozen=True)
class ReconstructJob(FigureJob):
    settings: OutlineSettings = OutlineSettings()  # the outline the image is rendered from

    def figure(self, model, image):
        from .figures import reconstruction

        return reconstruction(model, image, self.size, self.refine_steps, self.settings)


@dataclass(frozen=True)
class ExplainJob(FigureJob):
    size: int = PANEL_SIDE

    def figure(self, model, image):
        from ..models.inference import curves_of
        from .figures import explain_sheet

        return explain_sheet(image, curves_of(model, image, self.refine_steps), self.size)


@dataclass(frozen=True)
class InterpolateJob:
    image_a: Path
    image_b: Path
    output: Path  # a PNG strip, or (variable) a .ttf
    steps: int = 8  # frames, ends included (variable: named instances)
    size: int | None = None  # each frame's side (None: PANEL_SIDE; a variable font has none)
    svg_dir: Path | None = None  # one SVG a frame
    variable: bool = False  # a variable font between the references' whole fonts (axis BLND)
    checkpoint: Path | None = None  # variable: the transfer model; else the reconstruction model
    settings: OutlineSettings = OutlineSettings()
    force: bool = False

    def run(self, ui) -> int:
        if self.variable:
            return self._variable(ui)
        from ..limits import MAX_STRIP_PIXELS
        from ..models.inference import interpolate
        from .frames import write_frames

        check_png_name(self.output)
        size = self.size or PANEL_SIDE
        if self.steps * size * size > MAX_STRIP_PIXELS:
            raise OptionError(f"--steps {self.steps} --size {size}: a strip of {self.steps * size * size / 1e6:.0f} "
                              f"million pixels; at most {MAX_STRIP_PIXELS // 1_000_000} million (fewer steps or a "
                              "smaller size)")
        check_writable(self.output, self.force)
        model = _model(self.checkpoint)
        walk = interpolate(model, _image(self.image_a), _image(self.image_b), self.steps)
        written = write_frames(walk, self.output, size, self.svg_dir, self.force, self.settings)
        ui.info(f"wrote {self.output} ({self.steps} frames)"
                + (f" and {plural(len(written) - 1, 'SVG')} into {self.svg_dir}" if self.svg_dir else ""))
        return 0

    def _variable(self, ui) -> int:
        if self.output.suffix.lower() != ".ttf":
            raise OptionError(f"-o {self.output}: --variable writes a variable TrueType font (.ttf)")
        if self.svg_dir is not None:
            raise OptionError("--svg-dir does not go with --variable")
        if self.size is not None:
            raise OptionError("--size sets the strip's frames; a variable font has no pixel size")
        from .transfer import run_style_blend

        report = run_style_blend((self.image_a, self.image_b), self.output, self.steps, self.settings,
                                 checkpoint=self.checkpoint, force=self.force, log=ui.info)
        ui.info(f"wrote {self.output} ({plural(report.glyphs, 'glyph')}, axis BLND with {self.steps} instances)")
        return 0


@dataclass(frozen=True)
class SpecimenJob:
    font: Path
    output: Path  # .png or .html
    compare: Path | None = None  # a second font set under each line
    text: str | None = None  # in place of the sample and the pangram
    force: bool = False

    def run(self, ui) -> int:
        from ..fonts.specimen import specimen_html, specimen_png

        if self.text is not None and not self.text.strip():
            raise OptionError("--text: the text is empty")
        check_writable(self.output, self.force)
        suffix = self.output.suffix.lower()
        if suffix not in (".png", ".html", ".htm"):
            raise InputError(f"{self.output}: unknown specimen type {self.output.suffix!r} (use .png or .html)")
        (specimen_png if suffix == ".png" else specimen_html)(self.font, self.output, self.compare, self.text)
        ui.info(f"wrote {self.output}")
        return 0


@dataclass(frozen=True)
class TemplateJob:
    output: Path  # .pdf (every page), or .png / .svg (one file a page)
    spec: object  # glyph2vec.images.template.TemplateSpec
    force: bool = False

    def run(self, ui) -> int:
        from ..errors import Glyph2vecError
        from ..files import write_atomic
        from ..images.template import TEMPLATE_FORMATS, template_files

        fmt = self.output.suffix.lower().lstrip(".")
        if fmt not in TEMPLATE_FORMATS:
            raise InputError(f"{self.output}: unknown template type {self.output.suffix!r} (use .pdf, .png or .svg)")
        try:  # the options' values are checked as the layout is made: a bad one is a usage error
            files = template_files(self.spec, self.output, fmt)
        except Glyph2vecError as exc:
            raise OptionError(str(exc)) from None
        for path in files:
            check_writable(path, self.force)
        for path, data in files.items():
            write_atomic(path, data)
        ui.info(f"wrote {', '.join(map(str, files))}")
        return 0


@dataclass(frozen=True)
class PreprocessJob:
    inputs: tuple  # images and folders of images
    output: Path  # the folder of 64x64 canvases and contact.png
    fail_fast: bool = False
    force: bool = False

    def run(self, ui) -> int:
        from .vectorize import preprocess

        paths = _images(self.inputs)
        refuse_inputs_as_outputs([self.output], self.inputs)
        report = preprocess(paths, self.output, self.force, self.fail_fast)
        status = report_failures(ui, report)
        if report.glyphs:
            ui.info(f"normalised {plural(report.glyphs, 'glyph')} from {plural(len(paths), 'image')} into "
                    f"{self.output}")
        return status


def _images(inputs) -> list[Path]:
    from ..images.normalize import collect_images

    paths = collect_images(inputs)
    if not paths:
        raise InputError("no images found in " + ", ".join(map(str, inputs)))
    return paths


# --------------------------------------------------------------------------- datasets and training


@dataclass(frozen=True)
class DatasetBuildJob:
    inputs: tuple  # fonts, folders of fonts, list files
    output: Path  # the .npz
    chars: str = "upper"  # a set name or the characters (charsets.parse_chars)
    size: int = 64  # image side
    jobs: int | None = None  # worker processes (None: all cores)
    force: bool = False

    def run(self, ui) -> int:
        from ..charsets import parse_chars
        from ..learning.dataset import build_dataset, collect_font_paths, save_dataset

        check_writable(self.output, self.force)
        paths = collect_font_paths(self.inputs)
        if not paths:
            raise InputError("no font files found in " + ", ".join(map(str, self.inputs)))
        t = time.time()
        with closing(ui.progress()) as progress:
            progress.stage("fonts", len(paths))
            ds, report = build_dataset(paths, parse_chars(self.chars), self.size, self.jobs, progress=progress.advance)
        for reason, example in sorted(report.examples.items()):
            ui.info(f"skipped ({reason}), e.g. {example}")
        ui.info(report.summary() + f" in {time.time() - t:.1f} s")
        if len(ds) == 0:
            raise InputError("no usable fonts; nothing written")
        save_dataset(ds, self.output)
        ui.info(f"wrote {self.output}: {plural(len(ds), 'font')} x {plural(len(ds.chars), 'char')} at "
                f"{self.size}x{self.size}")
        return 0


@dataclass(frozen=True)
class DatasetShowJob:
    data: Path
    output: Path  # a .png
    fonts: int = 16  # rows
    force: bool = False

    def run(self, ui) -> int:
        check_png_name(self.output)
        from ..files import png_bytes, write_atomic
        from ..learning.dataset import contact_sheet, load_dataset

        ds = load_dataset(self.data)
        check_writable(self.output, self.force)
        write_atomic(self.output, png_bytes(contact_sheet(ds, self.fonts)))
        ui.info(f"wrote {self.output}")
        return 0


@dataclass(frozen=True)
class ReconModel:
    """``train recon``'s model (image -> curves) and the training options only it takes."""

    field: str = "exact"  # training field (models.config.FIELDS)
    lines_only: bool = False  # ablation: straight lines only
    tau: tuple = (0.0, 0.0)  # smooth max/min temperature of the distance field, annealed START -> END
    pixels: int = 0  # pixels sampled per step for the loss (0: all)
    revive: float = 0.0  # primitives owning less than this share of the ink become copies of used ones

    def config(self, width: int, blocks: tuple, ds):
        from ..models.config import ReconConfig

        if self.tau[0] > 0 and self.field != "distance":
            raise InputError("--tau smooths the distance field only: add --field distance")
        return ReconConfig(width=width, blocks=blocks, field=self.field, lines_only=self.lines_only)

    def train_options(self) -> dict:
        return dict(tau_start=self.tau[0], tau_end=self.tau[1], pixels=self.pixels, revive_below=self.revive)


@dataclass(frozen=True)
class VAEModel:
    """``train vae``: the VAE baseline."""

    beta: float = 1e-3  # KL weight against per-pixel L2

    def config(self, width: int, blocks: tuple, ds):
        from ..models.config import VAEConfig

        return VAEConfig(width=width, blocks=blocks, beta=self.beta)

    def train_options(self) -> dict:
        return {}


@dataclass(frozen=True)
class TransferModel:
    """``train transfer``: the one-shot style-transfer model (disentangled encoder + character classifier)."""

    warm: Path | None = None  # E_I and M_param from this reconstruction checkpoint
    field: str = "distance"
    lines_only: bool = False
    classifier: bool = True  # the auxiliary character classifier
    disentangle: bool = True  # style and content through two encoders (False: stacked as channels)
    pixels: int = 1024  # pixels sampled per step for L_rec (0: all)
    content_font: str = "gf-abeezee-400-normal.ttf"  # file name of the content font in the data
    frozen_base: bool = False  # E_I and M_param as warm gives them; train in its latent space
    latent_pretrain: int = 0  # with frozen_base: steps of M_sep/M_merge on the latent terms first

    def config(self, width: int, blocks: tuple, ds):
        from ..models.config import ReconConfig, TransferConfig

        return TransferConfig(recon=ReconConfig(width=width, blocks=blocks, field=self.field,
                                                lines_only=self.lines_only),
                              chars=ds.chars, classifier=self.classifier, disentangle=self.disentangle,
                              content_font=self.content_font, frozen_base=self.frozen_base,
                              latent_pretrain_steps=self.latent_pretrain)

    def train_options(self) -> dict:
        return dict(pixels=self.pixels, warm_start=str(self.warm) if self.warm else "")


@dataclass(frozen=True)
class LatentModel:
    """``train latent``: retrieval by the reference's code, then a learned correction (LatentTransferConfig)."""

    base: Path | None = None  # the frozen E_I, M_param and classifier (None: the shipped transfer.pt)
    neighbours: int | None = None  # None: the config's (so are the fields below)
    width: int | None = None
    layers: int | None = None
    bank_dims: int | None = None
    lambda_image: float | None = None
    pixels: int = 1024

    def _base(self) -> Path:
        from ..models.inference import default_transfer_checkpoint

        return self.base or default_transfer_checkpoint()

    def config(self, width: int, blocks: tuple, ds):
        from ..learning.train import latent_config

        given = {k: getattr(self, k) for k in ("neighbours", "width", "layers", "bank_dims", "lambda_image")}
        return latent_config(self._base(), ds.chars, **{k: v for k, v in given.items() if v is not None})

    def train_options(self) -> dict:
        return dict(pixels=self.pixels, warm_start=str(self._base()))


@dataclass(frozen=True)
class TrainJob:
    model: object  # ReconModel, VAEModel, TransferModel or LatentModel: the model and its own options
    data: Path
    val: Path
    out: Path  # run directory (last.pt, best.pt)
    steps: int | None = None  # None: TrainConfig's; with resume, a new total length
    batch: int | None = None  # None: TrainConfig's (so are the fields below left None)
    lr: float | None = None
    lr_final: float | None = None
    width: int | None = None  # None: ReconConfig's
    blocks: tuple | None = None
    seed: int | None = None
    val_every: int | None = None
    val_glyphs: int | None = None
    device: str = "auto"  # auto, cpu or cuda
    resume: bool = False
    threads: int | None = None
    init: Path | None = None  # start from this checkpoint's weights
    target: Path | None = None  # recon: the training fonts at a higher size

    def run(self, ui) -> int:
        from ..learning.config import TrainConfig
        from ..learning.dataset import load_dataset, same_glyphs
        from ..learning.train import train
        from ..models.config import ReconConfig

        train_ds, val_ds = load_dataset(self.data), load_dataset(self.val)
        target_ds = load_dataset(self.target) if self.target else None
        if target_ds is not None and not same_glyphs(target_ds, train_ds):
            raise InputError(f"{self.target}: not the same fonts and chars as {self.data}")
        if (self.out / "last.pt").exists() and not self.resume:
            raise InputError(f"{self.out}: holds a run already (use --resume to continue it)")
        given = {k: getattr(self, k) for k in ("batch", "lr", "lr_final", "seed", "val_every", "val_glyphs", "threads")}
        tcfg = TrainConfig(steps=self.steps or TrainConfig.steps, init=str(self.init) if self.init else "",
                           **{k: v for k, v in given.items() if v is not None}, **self.model.train_options())
        recon = ReconConfig()
        cfg = self.model.config(self.width or recon.width, tuple(self.blocks or recon.blocks), train_ds)
        train(cfg, tcfg, train_ds, val_ds, self.out, resume=self.resume, device=self.device, log=ui.info,
              steps=self.steps if self.resume else None, threads=self.threads or None, target_ds=target_ds)
        return 0


# --------------------------------------------------------------------------- evaluation


@dataclass(frozen=True)
class EvaluateReconJob:
    data: Path  # at the model's size
    hires: Path | None = None  # the same fonts at a higher size, for vector IoU
    checkpoint: Path | None = None
    glyphs: int = 520  # a fixed, seeded sample
    refine_steps: int = 0
    potrace: bool = False  # also score potrace
    vae: Path | None = None  # also score a VAE checkpoint
    json_out: Path | None = None
    force: bool = False

    def run(self, ui) -> int:
        if self.json_out is not None:
            check_writable(self.json_out, self.force)
        from ..learning.dataset import load_dataset
        from ..learning.evaluate import evaluate_reconstruction, evaluate_vae
        from ..models.checkpoint import load_checkpoint
        from ..models.vae import VAE

        ds = load_dataset(self.data)
        hi = load_dataset(self.hires) if self.hires else None
        metrics = evaluate_reconstruction(_model(self.checkpoint), ds, hi, self.glyphs, self.refine_steps,
                                          self.potrace)
        if self.vae is not None:
            metrics["vae"] = evaluate_vae(load_checkpoint(self.vae, VAE)[0], ds, self.glyphs)
        return write_json(ui, metrics, self.json_out)


def _transfer_model(checkpoint: Path | None):
    from .transfer import transfer_model

    return transfer_model(checkpoint)


@dataclass(frozen=True)
class EvaluateTransferJob:
    data: Path  # validation fonts with the model's characters
    train: Path | None = None  # adds the training-free rows (retrieval, latent kNN + offset, oracle)
    checkpoint: Path | None = None  # transfer model
    recon: Path | None = None  # reconstruction model of the latent kNN + offset row
    fonts: int = 60  # a seeded sample
    refine_steps: tuple = (0,)
    vector_fonts: int = 10  # fonts whose written outlines are also scored
    lpips: tuple | None = None  # (AlexNet weights, LPIPS linear layers)
    json_out: Path | None = None
    force: bool = False

    def run(self, ui) -> int:
        if self.json_out is not None:
            check_writable(self.json_out, self.force)
        from ..learning.dataset import load_dataset
        from ..learning.evaluate import evaluate_transfer

        perceptual = None
        if self.lpips:
            from ..learning.lpips import LPIPS

            perceptual = LPIPS.from_files(*self.lpips)
        model = _transfer_model(self.checkpoint)
        recon = _model(self.recon)
        val = load_dataset(self.data)
        train = load_dataset(self.train) if self.train else None
        metrics = evaluate_transfer(model, val, train, recon, self.fonts, tuple(self.refine_steps),
                                    vector_fonts=self.vector_fonts, perceptual=perceptual)
        return write_json(ui, metrics, self.json_out)


@dataclass(frozen=True)
class EvaluateTopologyJob:
    data: Path
    checkpoint: Path | None = None
    fonts: int = 30  # evaluate transfer's seeded sample and reference capitals
    json_out: Path | None = None
    force: bool = False

    def run(self, ui) -> int:
        if self.json_out is not None:
            check_writable(self.json_out, self.force)
        from ..learning.dataset import load_dataset
        from ..learning.evaluate import evaluate_topology

        metrics = evaluate_topology(_transfer_model(self.checkpoint), load_dataset(self.data), self.fonts)
        return write_json(ui, metrics, self.json_out)


# --------------------------------------------------------------------------- batches and the jobs that batch

#: The options that only a batch takes, and those that name one font's files (refused with --each).
BATCH_ONLY = ("--shard", "--summary", "--format")


@dataclass(frozen=True)
class Each:
    """A batch (``--each ROOT``): every subfolder or image of ``root`` one font, converted into ``-o``."""

    root: Path | None = None  # None: no batch
    shard: tuple | None = None  # (K, N): only the K-th of N shares of the fonts
    summary: Path | None = None  # the summary CSV [default: OUTDIR/summary.csv]
    fail_fast: bool = False

    def refuse(self, given: dict) -> None:
        """Options that name one font's files do not go with --each (and --each's own need it)."""
        if self.root is None:
            for name, value in given.items():
                if name in BATCH_ONLY and value is not None:
                    raise OptionError(f"{name} goes with --each (a batch of fonts)")
            return
        for name, value in given.items():
            if name not in BATCH_ONLY and value not in (None, (), False):
                raise OptionError(f"{name} does not go with --each (each font's files are named by the batch)")

    def run(self, ui, outdir: Path, converter, jobs: int | None, force: bool) -> int:
        """The batch (:func:`glyph2vec.jobs.batch.run_batch`) with its progress and summary: the exit status."""
        from ..parallel import usable_cpus
        from .batch import (FAILED, SKIPPED, WRITTEN, check_batch_paths, default_jobs, default_summary, find_fonts,
                            run_batch, shard)
        from .terminal import BatchProgress

        fonts = find_fonts(self.root, exclude=outdir)
        if self.shard is not None:
            fonts = shard(fonts, *self.shard)
        summary = self.summary or default_summary(outdir, self.shard)
        check_batch_paths(self.root, outdir, summary, fonts, converter, force)
        progress = BatchProgress(ui)
        t = time.perf_counter()
        results = run_batch(fonts, outdir, converter, jobs or default_jobs(fonts, converter, usable_cpus()), force,
                            self.fail_fast, summary, self.shard, on_start=progress.start, on_result=progress.result,
                            on_begin=progress.begin)
        counts = {s: sum(r.status == s for r in results) for s in (WRITTEN, SKIPPED, FAILED)}
        ui.info(f"{plural(len(fonts), 'font')}: {counts[WRITTEN]} written, {counts[SKIPPED]} skipped, "
                f"{counts[FAILED]} failed in {time.perf_counter() - t:.1f} s; summary in {summary}")
        return 1 if counts[FAILED] else 0


@dataclass(frozen=True)
class BatchingRun:
    """A command that makes one font from its job, or with :class:`Each` every font of a folder."""

    job: object  # the job of one font: VectorizeJob, StyleTransferJob
    each: Each = field(default_factory=Each)
    jobs: int | None = None  # CPUs to use (a batch: fonts made at once)


class VectorizeRun(BatchingRun):
    """``vectorize``: one job (:class:`glyph2vec.jobs.vectorize_job.VectorizeJob`: one font), or with :class:`Each` every font of a folder
    (:class:`glyph2vec.jobs.each.VectorizeEach`)."""

    def run(self, ui) -> int:
        job, each = self.job, self.each
        each.refuse({"INPUTS": job.inputs, "--font": job.font, "--preview": job.preview, "--shard": each.shard,
                     "--summary": each.summary, "--format": job.fmt, "--template": job.template})
        if each.root is not None:
            from .each import VectorizeEach

            return each.run(ui, job.output, VectorizeEach(job), self.jobs, job.force)
        if not job.inputs:
            raise OptionError("give the glyph images (files or folders), or --each ROOT for a batch of fonts")
        from ..images.sheet import glyphs_expected
        from ..outlines.fit import PARALLEL_MIN_GLYPHS, OutlineWorkers

        paths = _images(job.inputs)
        refuse_inputs_as_outputs([job.output, job.font, job.preview], job.inputs)
        progress = ui.progress()  # the stage and glyphs on one line, on a terminal
        progress.stage("loading the model")
        # the outline workers start first: they import the back end while torch and the model load
        with OutlineWorkers(None if glyphs_expected(paths) >= PARALLEL_MIN_GLYPHS else 1) as workers, \
                closing(progress):
            from ..models.inference import use_threads
            from .vectorize import vectorize_job

            use_threads(self.jobs)
            report = vectorize_job(job, paths, workers, fail_fast=each.fail_fast, progress=progress)
        for line in report.notes:
            ui.info(line)
        status = report_failures(ui, report)
        for extra in (job.font, job.preview):
            if extra is not None and Path(extra) in report.written:
                ui.info(f"wrote {extra}")
        if report.glyphs:
            ui.info(f"vectorized {plural(report.glyphs, 'glyph')} from {plural(len(paths), 'image')} into "
                    f"{job.output}")
        ui.debug("stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in report.timings.items()))
        return status


class StyleTransferRun(BatchingRun):
    """``style-transfer``: one job (:class:`glyph2vec.jobs.transfer_job.StyleTransferJob`: one font, or a family), or with :class:`Each`
    every reference of a folder, each a font (:class:`glyph2vec.jobs.each.TransferEach`)."""

    def run(self, ui) -> int:
        from ..names import HEAVIEST_WEIGHT, LIGHTEST_WEIGHT

        job, each = self.job, self.each
        each.refuse({"REFS": job.refs, "--svg-dir": job.svg_dir, "--curves": job.curves, "--preview": job.preview,
                     "--json": job.report_json, "--shard": each.shard, "--summary": each.summary,
                     "--weights": job.weights})
        if job.weights is not None:
            bad = [w for w in job.weights if not LIGHTEST_WEIGHT <= w <= HEAVIEST_WEIGHT]
            if bad:
                raise OptionError(f"--weights: {bad[0]} is outside {LIGHTEST_WEIGHT}-{HEAVIEST_WEIGHT}")
            if len(set(job.weights)) != len(job.weights):
                raise OptionError("--weights: a weight given twice")
            if job.style != DEFAULT_STYLE:
                raise OptionError("--style does not go with --weights (each font's style is its weight's name)")
            for name, value in {"--svg-dir": job.svg_dir, "--curves": job.curves, "--preview": job.preview}.items():
                if value is not None:
                    raise OptionError(f"{name} does not go with --weights (it names one font's files)")
        if job.variable and (job.weights is None or len(job.weights) < 2):
            raise OptionError("--variable needs --weights with two weights or more (the axis' ends)")
        if job.variable and job.fmt not in (None, "ttf"):
            raise OptionError("--variable writes a TrueType variable font (and UFO masters): leave out --format")
        if job.ref_char is not None and len(job.ref_char) != 1:
            raise InputError("--char names the letter of a single reference image (one character)")
        if each.root is not None:
            from .each import TransferEach

            if job.output.suffix.lower() in (".ttf", ".otf", ".woff2") or job.output.is_file():
                raise OptionError(f"-o {job.output}: with --each, -o names the folder for the fonts")
            return each.run(ui, job.output, TransferEach(replace(job, fmt=job.fmt or "ttf")), self.jobs, job.force)
        return self._one(ui)

    def _one(self, ui) -> int:
        from ..models.config import ALNUM
        from ..outlines.fit import PARALLEL_MIN_GLYPHS, OutlineWorkers

        job = self.job
        if not job.refs:
            raise OptionError("give the reference image(s), or --each REFS_DIR for a batch of fonts")
        fmt = job.fmt or ("ttf" if job.weights else job.output.suffix.lower().lstrip("."))
        if fmt not in ("ttf", "otf", "woff2", "ufo"):
            raise InputError(f"{job.output}: unknown font type {job.output.suffix!r} (use .ttf, .otf, .woff2 or "
                             ".ufo, or --format)")
        if job.weights and job.output.suffix.lower() in (".ttf", ".otf", ".woff2"):
            raise OptionError(f"-o {job.output}: with --weights, -o names the folder for the family's fonts")
        if job.ref_char is not None and len(job.refs) != 1:
            raise InputError("--char names the letter of a single reference image (one character)")
        if self.each.fail_fast:
            raise OptionError("--fail-fast goes with --each (a batch of fonts)")
        progress = ui.progress()
        progress.stage("starting")
        # the outline workers start first: they import the back end while torch and the model load
        with OutlineWorkers(None if len(job.chars or ALNUM) >= PARALLEL_MIN_GLYPHS else 1) as workers, \
                closing(progress):
            from ..models.inference import use_threads
            from .transfer import run_style_transfer

            use_threads(self.jobs)  # the CPUs this process may use, as vectorize
            report = run_style_transfer(replace(job, fmt=fmt), log=ui.info, warn=ui.warn, workers=workers,
                                        progress=progress)
        for line in report.warnings:  # what the job decided that the user should check
            ui.warn(line)
        wrote = ", ".join(map(str, report.written)) if job.weights else str(job.output)
        ui.info(f"wrote {wrote} ({plural(report.glyphs, 'glyph')}) in {sum(report.timings.values()):.2f} s")
        for extra in (job.svg_dir, job.curves, job.preview):
            if extra is not None:
                ui.info(f"wrote {extra}")
        if report.leans_on:  # provenance: a design sold as new should know what it was retrieved from
            ui.info(report.leans_on_line())
        ui.debug("stages: " + ", ".join(f"{k} {v:.2f} s" for k, v in report.timings.items()))
        return 0
