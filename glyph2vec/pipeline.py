"""End-to-end jobs above the geometry and the models: export, vectorize, refine.

Nothing here prints; the CLI reports. Functions take and return value types.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import numpy as np
import torch

from . import implicit
from .convention import DEFAULT, Convention
from .curves import Curves
from .fontio import FIXED_TIMESTAMP, GlyphOutline, OutlineSettings, glyph_outline, svg_document, write_font

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tif", ".tiff", ".webp")
#: Pixel value below which a pixel counts as ink when finding the ink box of a foreign image.
INK_THRESHOLD = 0.5


class InputError(ValueError):
    """Bad user input; the message names the file and the problem."""


def default_checkpoint() -> Path:
    """The reconstruction checkpoint shipped inside the package."""
    return Path(str(resources.files("glyph2vec") / "weights" / "recon.pt"))


# --------------------------------------------------------------------------- export


def outlines(curves: Curves, settings: OutlineSettings = OutlineSettings()) -> dict[str, GlyphOutline]:
    return {ch: glyph_outline(P, DEFAULT, settings) for ch, P in curves.glyphs.items()}


def export(curves: Curves, output: Path, family: str = "Glyph2vec", style: str = "Regular",
           settings: OutlineSettings = OutlineSettings(), timestamp: int | None = FIXED_TIMESTAMP) -> list[Path]:
    """Write a font (by suffix: .ttf .otf .woff2) or, for a directory, one SVG per glyph."""
    output = Path(output)
    outs = outlines(curves, settings)
    suffix = output.suffix.lower()
    if suffix in (".ttf", ".otf", ".woff2"):
        write_font(outs, output, suffix[1:], family=family, style=style, timestamp=timestamp)
        return [output]
    if suffix:
        raise InputError(f"{output}: unknown output type {suffix!r} (use .ttf, .otf, .woff2 or a directory)")
    output.mkdir(parents=True, exist_ok=True)
    written = []
    for ch, o in outs.items():
        path = output / f"{svg_name(ch)}.svg"
        path.write_text(svg_document(o), encoding="utf-8")
        written.append(path)
    return written


def svg_name(ch: str) -> str:
    """File stem for a character: the letter itself for A-Z a-z 0-9, else U+XXXX."""
    return ch if ch.isascii() and ch.isalnum() else f"U+{ord(ch):04X}"


# --------------------------------------------------------------------------- images

_NAME_PATTERNS = (re.compile(r"^(?:U\+|u\+|uni|u)([0-9A-Fa-f]{4,6})$"),)


def char_from_filename(path: Path) -> str | None:
    """'A.png' -> 'A', 'U+0041.png' / 'uni0041.png' -> 'A'; otherwise None."""
    stem = Path(path).stem
    if len(stem) == 1:
        return stem
    for pat in _NAME_PATTERNS:
        m = pat.match(stem)
        if m:
            return chr(int(m.group(1), 16))
    return None


def load_glyph_image(path: Path, convention: Convention = DEFAULT) -> np.ndarray:
    """Read an image as a glyph in the dataset convention: float32 (S, S), paper = 1.

    A grayscale ``S x S`` image is used as it is. Anything else is composited on
    white, converted to gray, cropped to its ink box (pixels darker than
    ``INK_THRESHOLD``), scaled so the box is the cap height tall (or narrower
    than the canvas), centred horizontally and stood on the baseline.
    """
    from PIL import Image, UnidentifiedImageError

    size = convention.canvas
    try:
        with Image.open(path) as im:
            im.load()
            if im.mode in ("RGBA", "LA", "PA") or (im.mode == "P" and "transparency" in im.info):
                bg = Image.new("RGBA", im.size, (255, 255, 255, 255))
                im = Image.alpha_composite(bg, im.convert("RGBA"))
            gray = im.convert("L")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise InputError(f"{path}: not a readable image ({exc})") from None
    a = np.asarray(gray, dtype=np.float32) / 255.0
    if a.shape == (size, size):
        if (a < INK_THRESHOLD).sum() == 0:
            raise InputError(f"{path}: the image has no ink (black glyph on white expected)")
        return a
    ink = a < INK_THRESHOLD
    if not ink.any():
        raise InputError(f"{path}: the image has no ink (black glyph on white expected)")
    rows, cols = np.nonzero(ink)
    crop = gray.crop((int(cols.min()), int(rows.min()), int(cols.max()) + 1, int(rows.max()) + 1))
    px_per_field = size / 2.0
    cap_px = convention.cap_height * px_per_field
    room_w = size - 2 * convention.margin * px_per_field
    scale = min(cap_px / crop.height, room_w / crop.width)
    w, h = max(1, round(crop.width * scale)), max(1, round(crop.height * scale))
    crop = crop.resize((w, h), Image.LANCZOS)
    canvas = Image.new("L", (size, size), 255)
    base_row = round((convention.baseline_y + 1.0) * px_per_field)
    canvas.paste(crop, ((size - w) // 2, base_row - h))
    return np.asarray(canvas, dtype=np.float32) / 255.0


def collect_images(inputs) -> list[Path]:
    out = []
    for item in inputs:
        item = Path(item)
        if item.is_dir():
            out += sorted(p for p in item.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())
        else:
            out.append(item)
    return out


# --------------------------------------------------------------------------- model


@torch.no_grad()
def encode(model, images: np.ndarray) -> torch.Tensor:
    """images (N, S, S) in [0, 1] -> params (N, v, p, 6)."""
    x = torch.as_tensor(images, dtype=torch.float32)[:, None]
    return model(x)


#: Adam learning rate of test-time refinement per training field, chosen by measurement on
#: val glyphs (vector IoU at 256 after 100 steps): for the exact field 5e-3 beat 2e-3 (52 glyphs,
#: 0.910 vs 0.903); for the distance field, which is invariant to the scale of P, 4e-2 gave 0.958
#: against 0.935 / 0.945 / 0.951 / 0.955 at 2e-3 / 5e-3 / 1e-2 / 2e-2 (52 glyphs; an intermediate
#: checkpoint of the shipped run, its step 2500).
REFINE_LR = {"exact": 5e-3, "distance": 4e-2, "relaxed": 5e-3}


def refine(model, params: torch.Tensor, images: np.ndarray, steps: int, lr: float | None = None) -> torch.Tensor:
    """Test-time refinement: optimise params (N, v, p, 6) against the images through the
    model's differentiable training field for ``steps`` Adam steps (``lr``: REFINE_LR of
    the model's field unless given)."""
    lr = REFINE_LR[model.cfg.field] if lr is None else lr
    if steps <= 0:
        return params
    size = images.shape[-1]
    target = torch.as_tensor(images, dtype=torch.float32).reshape(len(images), -1)
    pts = implicit.pixel_centres(size, size)
    P = params.detach().clone().requires_grad_(True)
    opt = torch.optim.Adam([P], lr=lr)
    for _ in range(steps):
        loss = ((model.occupancy(P, pts) - target) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return P.detach()
