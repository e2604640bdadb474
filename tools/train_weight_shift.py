"""Train and ship the learned weight correction (glyph2vec/weights/weight_shift.pt) on the shipped transfer
model's bank: every pair of one training family's weights (the bank's rows, tools/bank_fonts.py), every letter,
codes alone (about a minute on 2 CPU cores).

    python tools/train_weight_shift.py
"""

import time

import torch

from glyph2vec.models.checkpoint import save_checkpoint
from glyph2vec.models.config import WeightShiftConfig
from glyph2vec.models.family import BankFamilies, family_pairs, train_weight_shift
from glyph2vec.models.inference import bank_fonts, default_transfer_checkpoint, default_weight_shift_checkpoint
from glyph2vec.models.checkpoint import load_checkpoint
from glyph2vec.models.inference import TRANSFER_KINDS


def main() -> None:
    torch.set_num_threads(2)
    t = time.time()
    model = load_checkpoint(default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    fams = BankFamilies.from_rows(bank_fonts())
    with torch.no_grad():
        bank = model.bank()
    cfg = WeightShiftConfig(latent=bank.shape[-1], chars=bank.shape[1])
    shift = train_weight_shift(bank, fams, model.code_mean, model.code_std, cfg)
    save_checkpoint(default_weight_shift_checkpoint(), shift,
                    {"train_config": {"pairs": len(family_pairs(fams)), "seconds": round(time.time() - t)}}, half=True)
    print(f"wrote {default_weight_shift_checkpoint()} in {time.time() - t:.0f} s")


if __name__ == "__main__":
    main()
