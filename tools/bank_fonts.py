"""Write glyph2vec/weights/transfer_bank.tsv: which training font each row of the shipped transfer
model's bank of codes is, with its family, style, license, family key, weight and italic flag (from the
corpus manifest), so that style-transfer can say which training fonts its output leans on, the model card
can count them, and a family's other weights can be found (``style-transfer --weights``).

The bank's rows are the fonts of the training dataset in its order (``dataset build
../shared/fonts/train --chars alnum``, the fonts kept). This checks that order against the bank
itself: each checked font's own code of its letter must be nearest its own row.

    glyph2vec dataset build ../shared/fonts/train --chars alnum -o data/train62.npz
    python tools/bank_fonts.py data/train62.npz ../shared/fonts/manifest.tsv
"""

import csv
import sys
from pathlib import Path

import numpy as np
import torch

from glyph2vec.files import split_font_path
from glyph2vec.learning.dataset import load_dataset
from glyph2vec.models.checkpoint import load_checkpoint
from glyph2vec.models.inference import BANK_FONTS_FILE, TRANSFER_KINDS, default_transfer_checkpoint

#: Fonts whose own code is checked against its row of the bank.
CHECKED = 64


def main(data_path: str, manifest_path: str) -> None:
    ds = load_dataset(Path(data_path))
    model = load_checkpoint(default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    bank = model.bank()  # (F, C, latent)
    if bank.shape[0] != len(ds.paths):
        sys.exit(f"{data_path}: {len(ds.paths)} fonts, the bank holds {bank.shape[0]}")
    rng = np.random.default_rng(0)
    fonts = rng.choice(len(ds.paths), CHECKED, replace=False)
    c = ds.chars.index("A")
    with torch.no_grad():
        z = model.encode(torch.from_numpy(ds.images[fonts, c].astype(np.float32) / 255.0)[:, None])
    nearest = torch.cdist(z, bank[:, model.cfg.chars.index("A")]).argmin(dim=1).numpy()
    hits = int((nearest == fonts).sum())
    print(f"{hits} of {CHECKED} checked fonts nearest their own row of the bank")
    if hits < 0.9 * CHECKED:
        sys.exit("the dataset's font order is not the bank's")
    with open(manifest_path, newline="", encoding="utf-8") as f:
        rows = {r["file"]: r for r in csv.DictReader(f, delimiter="\t")}
    out = Path("glyph2vec/weights") / BANK_FONTS_FILE
    with open(out, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, delimiter="\t", lineterminator="\n")
        w.writerow(["row", "file", "family", "style", "license", "family_key", "weight", "italic"])
        for k, p in enumerate(ds.paths):
            name = split_font_path(p)[0].name
            r = rows.get(name, {})
            w.writerow([k, name, r.get("family", ""), r.get("style", ""), r.get("license", "") or "unknown",
                        r.get("family_key", "") or name, r.get("weight", "") or "400", r.get("italic", "") or "0"])
    print(f"wrote {out} ({len(ds.paths)} fonts)")


if __name__ == "__main__":
    main(*sys.argv[1:])
