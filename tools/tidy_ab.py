"""The tidy step's A/B on generated outlines: ``benchmarks.measures.generated_outlines`` on the first 12 of
``evaluate transfer``'s seeded val fonts, the style-transfer font written tidied (the default) and
untidied (``previous``), in one run: wiggle, sharp turns and points per subset, and the written
font's SSIM / L1 at 64x64 against the true glyphs.

    python tools/tidy_ab.py [FONTS]        (needs data/val62.npz: glyph2vec dataset build ... --chars alnum)
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

if __name__ == "__main__":  # the outline workers are spawned: they import this file again
    from benchmarks.measures import generated_outlines
    from glyph2vec.outlines.policy import OutlineSettings
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import TRANSFER_KINDS, default_checkpoint, default_transfer_checkpoint
    from glyph2vec.models.recon import ReconModel

    model = load_checkpoint(default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    recon = load_checkpoint(default_checkpoint(), ReconModel)[0]
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 12
    r = generated_outlines(model, recon, load_dataset(Path("data/val62.npz")), n, previous=OutlineSettings(tidy=None))
    rows = {m: {s: {k: round(float(v), 4) for k, v in d.items()} for s, d in subs.items()} for m, subs in r["rows"].items()}
    written = {m: {s: {k: round(float(v), 4) for k, v in d.items()} for s, d in subs.items()}
               for m, subs in r["written"].items()}
    print(json.dumps({"rows": rows, "written": written}, indent=1))
