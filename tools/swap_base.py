"""A transfer checkpoint whose frozen base (E_I and M_param) is another reconstruction model's, its character
classifier kept: the base that ``glyph2vec train latent --base`` then builds its bank from. Its record's cost
is the transfer checkpoint's own plus the reconstruction run's own (each run's CPU-seconds counted once).

    python tools/swap_base.py glyph2vec/weights/transfer.pt runs/recon94/best.pt runs/base94.pt
"""

import sys

from glyph2vec.models.checkpoint import load_checkpoint, save_checkpoint
from glyph2vec.models.inference import TRANSFER_KINDS
from glyph2vec.models.recon import ReconModel


def _own_cpu(row: dict) -> float:
    return float(row.get("cpu_total_s", 0.0)) - float(row.get("inherited_cpu_s", 0.0))


def main(transfer_path: str, recon_path: str, out: str) -> None:
    model, blob = load_checkpoint(transfer_path, TRANSFER_KINDS)
    recon, rblob = load_checkpoint(recon_path, ReconModel)
    if recon.cfg != model.recon.cfg:
        sys.exit(f"{recon_path}: its config differs from {transfer_path}'s base")
    model.recon.load_state_dict(recon.state_dict())
    last, rlast = (blob.get("history") or [{}])[-1], (rblob.get("history") or [{}])[-1]
    cpu = float(last.get("cpu_total_s", 0.0)) + _own_cpu(rlast)
    wall = float(last.get("wall_total_s", 0.0)) + float(rlast.get("wall_s", 0.0))
    row = {"step": 0, "cpu_total_s": cpu, "wall_total_s": wall, "base_of": [transfer_path, recon_path]}
    save_checkpoint(out, model, {"history": [row], "step": 0})
    print(f"wrote {out}: {transfer_path}'s classifier on {recon_path}'s base; {cpu / 3600:.2f} CPU-hours so far")


if __name__ == "__main__":
    main(*sys.argv[1:4])
