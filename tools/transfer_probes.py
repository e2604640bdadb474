"""Training-free probes of the one-reference transfer on ``evaluate transfer``'s 30 seeded val fonts (SSIM / L1
at 64x64 against the true glyphs, as ``style-transfer`` generates them): what retrieval, the neighbours' count
and the bank's compression are worth to the shipped model.

    python tools/transfer_probes.py PROBE [PROBE ...]      (needs data/val62.npz; "bank:" probes data/train62.npz)

PROBE is one of
    shipped              the model as shipped
    rerank:M             the M nearest bank fonts by code distance, the K kept those whose reference letter
                         decodes nearest the reference image (L1 of the exact field)
    rerank+code:M        the same, ranked by image L1 and code distance, each over its least
    k:K1,K2,...          K neighbours (the model is trained with 4); several: their codes averaged
    noise:N@S            the codes averaged over N draws of Gaussian noise of S spreads on the reference's code
    split:R@O            the neighbours retrieved by the reference's code refined R steps, the offset and the
                         correction from it refined O steps (shipped: 30@30)
    bank:full            the bank's codes replaced by the encoder's full float codes of the training glyphs
    bank:D               the bank rebuilt with D principal components (int8)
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
    from glyph2vec.learning.metrics import row_scores
    from glyph2vec.models import inference as I
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.shapes import implicit

    val = load_dataset(Path("data/val62.npz"))
    model = load_checkpoint(I.default_transfer_checkpoint(), I.TRANSFER_KINDS)[0]
    chars, upper = model.cfg.chars, "".join(c for c in model.cfg.chars if c.isupper())
    fonts, refs = E.seeded_references(len(val), 30, chars)  # evaluate transfer's fonts and capitals
    truth = val.images[fonts].astype(np.float32) / 255.0
    shipped = {name: getattr(model, name) for name in ("retrieve", "codes_for", "bank", "nearest")}
    buffers = {k: getattr(model, k).clone() for k in ("bank_q", "bank_scale", "bank_basis", "code_mean", "code_std")}
    state = {}

    def reranked(z_refs, ref_idx, exclude=None):
        bank, M = model.bank(), state["M"]
        d = ((bank[:, ref_idx] - z_refs[None]) ** 2).sum(-1).sum(-1)
        top = torch.topk(d, M, largest=False).indices
        drawn = implicit.exact_raster(model.recon.decode(bank[top][:, ref_idx].reshape(M * len(ref_idx), -1)),
                                      val.size).reshape(M, len(ref_idx), val.size, val.size)
        e = (drawn - torch.as_tensor(state["images"])[None]).abs().mean((-1, -2)).sum(-1)
        if state["with_code"]:
            e = e / e.min() + d[top] / d[top].min()
        keep = torch.topk(e, model.cfg.neighbours, largest=False).indices
        return top[keep], d[top[keep]]

    def averaged(z_refs, ref_idx, idx, exclude=None):
        outs = []
        for K in state["Ks"]:
            model.cfg.neighbours = K
            for s in range(state["draws"]):
                g = torch.Generator().manual_seed(s)
                shift = state["spread"] * torch.randn(z_refs.shape, generator=g) * model.code_std if s else 0
                outs.append(shipped["codes_for"](z_refs + shift, ref_idx, idx, exclude))
        model.cfg.neighbours = 4
        out = torch.stack(outs).mean(0)
        for k in range(len(ref_idx)):  # a reference letter takes its own code
            out = torch.where((idx == ref_idx[k])[:, None], z_refs[k], out)
        return out

    def nearest_by_other(z_refs, ref_idx, exclude=None):
        return shipped["nearest"](state["z_retrieval"], ref_idx, exclude)

    def train_codes():
        path = Path("data/train62_codes.pt")
        if not path.exists():
            g = load_dataset(Path("data/train62.npz")).images
            flat = g.reshape(-1, g.shape[-2], g.shape[-1])
            with torch.no_grad():
                z = torch.cat([model.encode(torch.as_tensor(flat[i:i + 1024], dtype=torch.float32)[:, None] / 255.0)
                               for i in range(0, len(flat), 1024)])
            torch.save(z.view(g.shape[0], g.shape[1], -1), path)
        return torch.load(path, weights_only=True)

    for probe in sys.argv[1:]:
        for name, fn in shipped.items():
            setattr(model, name, fn)
        for k, v in buffers.items():
            setattr(model, k, v.clone())
        model._codes = None
        kind, _, arg = probe.partition(":")
        if kind.startswith("rerank"):
            state.update(M=int(arg), with_code=kind == "rerank+code")
            model.retrieve = reranked
        elif kind in ("k", "noise"):
            Ks, draws, spread = [4], 1, 0.0
            if kind == "k":
                Ks = [int(k) for k in arg.split(",")]
            else:
                n, s = arg.split("@")
                draws, spread = int(n), float(s)
            state.update(Ks=Ks, draws=draws, spread=spread)
            model.codes_for = averaged
        elif kind == "split":
            state["split"] = tuple(int(v) for v in arg.split("@"))
            model.nearest = nearest_by_other
        elif kind == "bank":
            Z = train_codes()
            if arg == "full":
                model.bank = lambda Z=Z: Z
            else:
                model.cfg.bank_dims = int(arg)
                model.bank_scale, model.bank_basis = torch.ones(int(arg)), torch.zeros(int(arg), Z.shape[-1])
                model.fill_bank(Z)
                for k in ("code_mean", "code_std"):  # the MLP's input scaling as trained
                    getattr(model, k).copy_(buffers[k])
                model._codes = None
            err = float((model.bank() - Z).pow(2).mean() / Z.var())
            probe += f" (relative error of the bank {err:.4f})"
        elif kind != "shipped":
            sys.exit(f"transfer_probes: unknown probe {probe!r}")
        t, preds = time.perf_counter(), []
        for k in range(len(fonts)):
            imgs = truth[k][[chars.index(refs[k])]]
            state["images"] = imgs
            steps = I.CODE_REFINE_STEPS
            if kind == "split":
                retrieval, steps = state["split"]
                with torch.no_grad():
                    state["z_retrieval"] = I.refine_code(model.recon, model.encode(torch.as_tensor(imgs)[:, None]),
                                                         imgs, retrieval, I.CODE_REFINE_LR)
            P = I.transfer_params(model, imgs, [refs[k]], chars, 0, I.FOLLOW_REF_STEPS, code_steps=steps)
            preds.append(implicit.exact_raster(torch.from_numpy(np.stack([P[c] for c in chars])), val.size).numpy())
        r = row_scores(np.stack(preds), truth, chars, upper, None)
        print(f"{probe}: SSIM A-Z {r['upper']['ssim']:.4f} L1 {r['upper']['l1_255']:.2f}, all 62 "
              f"{r['all']['ssim']:.4f} / {r['all']['l1_255']:.2f}; {(time.perf_counter() - t) / len(fonts):.2f} s a font",
              flush=True)
