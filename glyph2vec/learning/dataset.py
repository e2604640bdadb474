"""Glyph image datasets built from font files (``glyph2vec dataset``).

A dataset is an ``.npz`` file holding

* ``images``: uint8 (fonts, chars, size, size), 255 = paper, 0 = ink,
* ``paths``: the source file of each font (``path#index`` inside collections),
* ``chars``, ``size``, ``convention_version`` and ``format_version``.

Glyphs are rendered by :func:`glyph2vec.fonts.read.render_font`, i.e. with the same
coordinate convention the font writer uses.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence


import numpy as np

from ..shapes.convention import CONVENTION_VERSION
from ..charsets import UPPER, parse_chars
from ..parallel import process_pool, stop_pool, usable_cpus
from .metrics import iou
from ..errors import Glyph2vecError
from ..fonts.read import READ_SUFFIXES, FontReadError, open_fonts, render_font

DATASET_FORMAT_VERSION = 1
DEFAULT_CHARS = UPPER
#: A font counts as "scaled down" when its glyphs had to shrink by more than this factor to fit.
SCALED_DOWN_BELOW = 0.999
#: Lowercase letters whose capital has a different shape in ordinary fonts (not c o s v w x z ...);
#: when these look like their capitals (IoU of the normalised ink), the font is small-caps or unicase.
CASE_DISTINCT = "abdeghnqr"
CAPS_LIKE_IOU = 0.75


class DatasetError(Glyph2vecError):
    """A dataset file is missing, malformed or of another version."""


@dataclass(frozen=True)
class GlyphDataset:
    images: np.ndarray  # (F, C, S, S) uint8
    paths: tuple[str, ...]
    chars: str
    size: int

    def __len__(self) -> int:
        return self.images.shape[0]

    def floats(self) -> np.ndarray:
        """Images as float32 in [0, 1], white = 1 (a new array)."""
        return self.images.astype(np.float32) / 255.0


@dataclass
class BuildReport:
    fonts_read: int = 0
    kept: int = 0
    skipped: Counter = field(default_factory=Counter)  # reason -> count
    examples: dict = field(default_factory=dict)  # reason -> first "path: detail"
    fit_scales: list = field(default_factory=list)  # kept fonts' fit factors (1: at the cap height)
    caps_like: list = field(default_factory=list)  # kept fonts whose lowercase looks like capitals

    @property
    def scaled_down(self) -> list:
        return [f for f in self.fit_scales if f < SCALED_DOWN_BELOW]

    def summary(self) -> str:
        parts = [f"fonts read: {self.fonts_read}", f"kept: {self.kept}"]
        parts += [f"skipped ({reason}): {n}" for reason, n in sorted(self.skipped.items())]
        small = self.scaled_down
        if small:
            parts.append(f"scaled down to fit: {len(small)} (median x{float(np.median(small)):.3f}, "
                         f"least x{min(small):.3f})")
        if self.caps_like:
            parts.append(f"small-caps or unicase lowercase (kept): {len(self.caps_like)}")
        return ", ".join(parts)


def same_glyphs(a: GlyphDataset, b: GlyphDataset) -> bool:
    """Whether two datasets hold the same fonts (by file name, in order) and chars, at any sizes."""
    return a.chars == b.chars and [Path(p).name for p in a.paths] == [Path(p).name for p in b.paths]


def collect_font_paths(inputs: Iterable[Path]) -> list[Path]:
    """Expand font files, folders (recursive) and list files (one path a line)."""
    out: list[Path] = []
    for item in inputs:
        item = Path(item)
        if item.is_dir():
            out += sorted(p for p in item.rglob("*") if p.suffix.lower() in READ_SUFFIXES and p.is_file())
        elif item.suffix.lower() in READ_SUFFIXES:
            if not item.is_file():
                raise DatasetError(f"{item}: no such font file")
            out.append(item)
        elif item.is_file():
            base = item.parent
            for line in item.read_text(encoding="utf-8").splitlines():
                line = line.strip()
                if line and not line.startswith("#"):
                    p = Path(line)
                    out.append(p if p.is_absolute() else base / p)
        else:
            raise DatasetError(f"{item}: no such file or folder")
    return out


def _render_path(args):
    path, chars, size = args
    results = []
    try:
        fonts = open_fonts(Path(path))
    except FontReadError as exc:
        return [(str(path), None, exc.reason, exc.detail)]
    for index, font in enumerate(fonts):
        name = f"{path}#{index}" if len(fonts) > 1 else str(path)
        try:
            g = render_font(font, chars, size)
            results.append((name, g, None, None))
        except FontReadError as exc:
            results.append((name, None, exc.reason, exc.detail))
    return results


def _normalised_ink(img: np.ndarray, side: int = 24) -> np.ndarray | None:
    """The ink box of a uint8 glyph image (0 = ink) resized to ``side`` x ``side``, as booleans."""
    from PIL import Image

    rows, cols = np.nonzero(img < 128)
    if rows.size == 0:
        return None
    crop = img[rows.min():rows.max() + 1, cols.min():cols.max() + 1]
    return np.asarray(Image.fromarray(crop).resize((side, side), Image.BILINEAR)) < 128


def caps_like_lowercase(images: np.ndarray, chars: str) -> bool:
    """Whether a font's lowercase is its capitals (small caps, unicase): the letters of
    CASE_DISTINCT, cropped to the ink, overlap their capitals by CAPS_LIKE_IOU on average."""
    scores = []
    for lc in CASE_DISTINCT:
        if lc in chars and lc.upper() in chars:
            a = _normalised_ink(images[chars.index(lc)])
            b = _normalised_ink(images[chars.index(lc.upper())])
            if a is not None and b is not None:
                scores.append(iou(a, b))
    return bool(scores) and float(np.mean(scores)) >= CAPS_LIKE_IOU


def build_dataset(
    paths: Sequence[Path],
    chars: str = DEFAULT_CHARS,
    size: int = 64,
    jobs: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> tuple[GlyphDataset, BuildReport]:
    """Render every usable face of ``paths``; drop exact duplicates (same outlines)."""
    chars = parse_chars(chars)
    if size < 8:
        raise DatasetError(f"size {size} is too small (at least 8)")
    jobs = jobs or usable_cpus()
    report = BuildReport()
    kept_images, kept_paths, seen = [], [], set()
    tasks = [(str(p), chars, size) for p in paths]

    def consume(results):
        for name, glyphs, reason, detail in results:
            report.fonts_read += 1
            if glyphs is not None and glyphs.outline_hash in seen:
                reason, detail, glyphs = "duplicate", "same outlines as a kept font", None
            if glyphs is None:
                report.skipped[reason] += 1
                report.examples.setdefault(reason, f"{name}: {detail}" if detail else name)
                continue
            seen.add(glyphs.outline_hash)
            kept_images.append(glyphs.images)
            kept_paths.append(name)
            report.kept += 1
            report.fit_scales.append(glyphs.fit_scale)
            if caps_like_lowercase(glyphs.images, chars):
                report.caps_like.append(name)
        if progress:
            progress(1)

    if jobs == 1:
        for t in tasks:
            consume(_render_path(t))
    else:
        pool = process_pool(jobs)
        try:
            for results in pool.map(_render_path, tasks, chunksize=8):
                consume(results)
        except BaseException:  # Ctrl-C, SIGTERM, an error: the workers are ended now, not waited for
            stop_pool(pool)
            raise
        pool.shutdown(wait=True)
    images = np.stack(kept_images) if kept_images else np.zeros((0, len(chars), size, size), np.uint8)
    return GlyphDataset(images, tuple(kept_paths), chars, size), report


def save_dataset(ds: GlyphDataset, path: Path) -> None:
    """Write atomically (:func:`glyph2vec.files.atomic_file`)."""
    from ..files import atomic_file

    with atomic_file(path) as f:
        np.savez(
            f,
            images=ds.images,
            paths=np.array(ds.paths, dtype=str),
            chars=np.array(ds.chars),
            size=np.array(ds.size),
            convention_version=np.array(CONVENTION_VERSION),
            format_version=np.array(DATASET_FORMAT_VERSION),
        )


def load_dataset(path: Path) -> GlyphDataset:
    """Load a dataset, checking its format and convention versions."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            keys = set(z.files)
            need = {"images", "paths", "chars", "size", "convention_version", "format_version"}
            if not need <= keys:
                raise DatasetError(f"{path}: not a glyph2vec dataset (missing {sorted(need - keys)})")
            fv, cv = int(z["format_version"]), int(z["convention_version"])
            if fv != DATASET_FORMAT_VERSION:
                raise DatasetError(f"{path}: dataset format version {fv}, expected {DATASET_FORMAT_VERSION}")
            if cv != CONVENTION_VERSION:
                raise DatasetError(f"{path}: convention version {cv}, expected {CONVENTION_VERSION}; rebuild it")
            images = z["images"]
            ds = GlyphDataset(images, tuple(str(p) for p in z["paths"]), str(z["chars"]), int(z["size"]))
    except DatasetError:
        raise
    except (OSError, ValueError, EOFError) as exc:
        raise DatasetError(f"{path}: cannot read dataset ({exc})") from None
    if ds.images.ndim != 4 or ds.images.shape[1:] != (len(ds.chars), ds.size, ds.size) or ds.images.dtype != np.uint8:
        raise DatasetError(f"{path}: images have shape {ds.images.shape}, inconsistent with chars/size")
    return ds


def contact_sheet(ds: GlyphDataset, fonts: int = 16) -> np.ndarray:
    """One row per font (the first ``fonts``), one column per char: uint8 (H, W)."""
    n = min(fonts, len(ds))
    s, c = ds.size, len(ds.chars)
    sheet = np.full((max(n, 1) * (s + 1), c * (s + 1)), 200, dtype=np.uint8)
    for i in range(n):
        for j in range(c):
            sheet[i * (s + 1): i * (s + 1) + s, j * (s + 1): j * (s + 1) + s] = ds.images[i, j]
    return sheet
