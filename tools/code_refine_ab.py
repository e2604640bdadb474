"""The references' code refinement (``models.inference.refine_code``) measured on ``evaluate transfer``'s 30
seeded val fonts: SSIM / L1 at 64x64 against the true glyphs, as ``style-transfer`` generates them (the
reference letters then follow their images), for each STEPS@LR given (0: the encoder's code as it is); beside
it, how near the references' refined codes themselves decode to their images (exact field, 64x64): what an
encoder trained to give codes that decode to the reference would at best reach.

    python tools/code_refine_ab.py SHOTS STEPS@LR [STEPS@LR ...]     (SHOTS 1, 2 or 4; needs data/val62.npz)
"""

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

if __name__ == "__main__":
    import numpy as np
    import torch

    from glyph2vec.learning import evaluate as E
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.learning.metrics import row_scores, ssim_batch
    from glyph2vec.models import inference as I
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.shapes import implicit

    model = load_checkpoint(I.default_transfer_checkpoint(), I.TRANSFER_KINDS)[0]
    val = load_dataset(Path("data/val62.npz"))
    chars = model.cfg.chars
    rng = np.random.default_rng(E.TRANSFER_SEED)  # the references evaluate_transfer draws
    fonts = np.sort(rng.choice(len(val), size=30, replace=False))
    upper = "".join(c for c in chars if c.isupper())
    refs = [upper[i] for i in rng.integers(0, len(upper), size=len(fonts))]
    few = [list(rng.choice([c for c in upper if c != r], size=3, replace=False)) + [r] for r in refs]
    truth = val.images[fonts].astype(np.float32) / 255.0
    shots = sys.argv[1]
    for spec in sys.argv[2:]:
        steps, lr = spec.split("@")
        I.CODE_REFINE_LR = float(lr)
        t, preds, own, drawn = time.perf_counter(), [], [], []
        for k in range(len(fonts)):
            letters = [refs[k]] if shots == "1" else ([few[k][0], few[k][-1]] if shots == "2" else few[k])
            imgs = truth[k][[chars.index(c) for c in letters]]
            with torch.no_grad():
                z = I.refine_code(model.recon, model.encode(torch.as_tensor(imgs)[:, None]), imgs, int(steps),
                                  I.CODE_REFINE_LR)
                own.append(implicit.exact_raster(model.recon.decode(z), val.size).numpy())
            drawn.append(imgs)
            P = I.transfer_params(model, imgs, letters, chars, 0, I.FOLLOW_REF_STEPS, code_steps=int(steps))
            preds.append(implicit.exact_raster(torch.from_numpy(np.stack([P[c] for c in chars])), val.size).numpy())
        r = row_scores(np.stack(preds), truth, chars, upper, None)
        own, drawn = np.concatenate(own), np.concatenate(drawn)
        print(f"{shots}-shot {spec}: SSIM A-Z {r['upper']['ssim']:.4f} L1 {r['upper']['l1_255']:.2f}, all 62 "
              f"{r['all']['ssim']:.4f} / {r['all']['l1_255']:.2f}; the references' codes decoded SSIM "
              f"{ssim_batch(own, drawn).mean():.4f} L1 {np.abs(own - drawn).mean() * 255:.2f}; "
              f"{(time.perf_counter() - t) / len(fonts):.2f} s a font", flush=True)
