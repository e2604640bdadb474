"""Two transfer models on the same 30 val fonts and references (`evaluate_transfer`'s seeded draw over
data/val94.npz): a 94-character model on all of them, a 62-character one on their A-Z a-z 0-9 (docs/TRAINING_NOTES.md,
"94 characters"; VF=10 also scores the written outlines of 10 fonts).

    git show 8b35ac4:glyph2vec/weights/transfer.pt > /tmp/transfer62.pt   (the model before, 62 characters)
    python tools/compare_transfer.py old=/tmp/transfer62.pt new=glyph2vec/weights/transfer.pt
"""
import json
import os
import sys
import time
from glyph2vec.learning.dataset import load_dataset, GlyphDataset
from glyph2vec.learning.evaluate import evaluate_transfer
from glyph2vec.models.checkpoint import load_checkpoint
from glyph2vec.models.inference import TRANSFER_KINDS, default_checkpoint
from glyph2vec.models.recon import ReconModel
from glyph2vec.models.config import ALNUM
if __name__ == "__main__":
    val = load_dataset("data/val94.npz")
    idx = [val.chars.index(c) for c in ALNUM]
    val62 = GlyphDataset(val.images[:, idx], val.paths, ALNUM, val.size)
    recon = load_checkpoint(default_checkpoint(), ReconModel)[0]
    out = {}
    for name, ck in [(a.split("=")[0], a.split("=")[1]) for a in sys.argv[1:]]:
        model = load_checkpoint(ck, TRANSFER_KINDS)[0]
        ds = val if len(model.cfg.chars) == 94 else val62
        t = time.time()
        r = evaluate_transfer(model, ds, None, recon, 30, (0,), vector_fonts=int(os.environ.get("VF", "0")))
        out[name] = r
        for row, v in r["rows"].items():
            print(name, row, {k: (round(v[k]["ssim"], 4), round(v[k]["l1_255"], 2)) for k in v if isinstance(v[k], dict) and "ssim" in v[k]}, f"{time.time()-t:.0f}s", flush=True)
    json.dump(out, open("compare_transfer.json", "w"), indent=1, default=str)  # every row, both models
