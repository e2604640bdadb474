"""Contact sheet of generated fonts at display size: benchmarks/generated-300px.png.

The README's main command's font (``style-transfer examples/abeezee/R.png``) set at 300 px beside
ABeeZee, then three val fonts' one-shot transfers (evaluate transfer's seeded fonts and reference
letters) beside their true fonts. Run from the repository root:

    python tools/generated_sheet.py [--val data/val62.npz] [--out benchmarks/generated-300px.png]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from glyph2vec.learning.dataset import load_dataset
from glyph2vec.learning.evaluate import TRANSFER_SEED
from glyph2vec.files import split_font_path
from glyph2vec.fonts.build import write_font
from glyph2vec.models.inference import TRANSFER_KINDS
from glyph2vec.models.checkpoint import load_checkpoint
from glyph2vec.models.inference import FOLLOW_REF_STEPS, default_transfer_checkpoint, transfer_params
from glyph2vec.jobs.transfer import StyleTransferJob, run_style_transfer
from glyph2vec.outlines.pipeline import fit_outlines
from glyph2vec.fonts.specimen import SAMPLE, truetype

PX = 300
ABEEZEE = Path("../shared/fonts/train/gf-abeezee-400-normal.ttf")


def line(font: Path, label: str, px: int = PX) -> Image.Image:
    f = truetype(font, px)
    asc, desc = f.getmetrics()
    im = Image.new("L", (int(f.getlength(SAMPLE)) + 260, asc + desc + 10), 255)
    d = ImageDraw.Draw(im)
    d.text((250, 5), SAMPLE, font=f, fill=0)
    d.text((8, 8), label, font=ImageFont.load_default(24), fill=110)
    return im


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--val", type=Path, default=Path("data/val62.npz"))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/generated-300px.png"))
    ap.add_argument("--px", type=int, default=PX, help="the size the lines are set at")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        ours = Path(d) / "abeezee-transfer.ttf"
        run_style_transfer(StyleTransferJob(refs=(Path("examples/abeezee/R.png"),), output=ours))
        rows += [line(ours, "style-transfer\nR.png", a.px), line(ABEEZEE, "ABeeZee\n(true)", a.px)]
        val = load_dataset(a.val)
        model, _ = load_checkpoint(default_transfer_checkpoint(), TRANSFER_KINDS)
        chars = model.cfg.chars
        rng = np.random.default_rng(TRANSFER_SEED)  # evaluate transfer's draw
        fonts = np.sort(rng.choice(len(val), size=min(60, len(val)), replace=False))
        upper = "".join(c for c in chars if c.isupper())
        refs = [upper[i] for i in rng.integers(0, len(upper), size=len(fonts))]
        for k in (1, 4, 12):  # Andika bold italic, Comic Neue, Linden Hill: three unlike styles
            truth = val.images[fonts[k]].astype(np.float32) / 255.0
            P = transfer_params(model, truth[[chars.index(refs[k])]], [refs[k]], chars, 0, FOLLOW_REF_STEPS)
            path = Path(d) / f"val{k}.ttf"
            write_font(fit_outlines(P), path, "ttf")
            true_file = split_font_path(val.paths[fonts[k]])[0]
            rows += [line(path, f"from its {refs[k]}", a.px), line(true_file, f"{true_file.stem[:18]}\n(true)", a.px)]
    w = max(r.width for r in rows)
    sheet = Image.new("L", (w, sum(r.height for r in rows)), 255)
    y = 0
    for r in rows:
        sheet.paste(r, (0, y))
        y += r.height
    sheet.save(a.out, optimize=True)
    print(f"wrote {a.out} ({sheet.width}x{sheet.height})")


if __name__ == "__main__":
    main()
