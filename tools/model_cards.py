"""Write the shipped models' cards (glyph2vec/weights/MODEL_CARD.md, TRANSFER_MODEL_CARD.md,
WEIGHT_SHIFT_MODEL_CARD.md) from the
checkpoints' own records: config, training config, validation history, cost, and what the transfer
model's bank holds. The measured figures are in BENCHMARKS.md (``make bench``, which writes nothing
into the package); how the models were trained and chosen is in docs/TRAINING_NOTES.md.

    python tools/model_cards.py
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the benchmarks beside the package

from benchmarks.model import write_model_card  # noqa: E402
from benchmarks.transfer import write_transfer_card
from glyph2vec.models.checkpoint import read_blob
from glyph2vec.models.inference import default_checkpoint, default_transfer_checkpoint, default_weight_shift_checkpoint

WEIGHTS = Path("glyph2vec/weights")


def write_weight_shift_card(path: Path, blob: dict) -> None:
    """The card of the learned weight correction (``style-transfer --weights``)."""
    cfg, train = blob["config"], blob.get("train_config", {})
    params = sum(v.numel() for k, v in blob["state_dict"].items() if not k.startswith("code_"))
    path.write_text("\n".join([
        "# Model card: `weight_shift.pt`", "",
        "What `style-transfer --weights` adds to each letter's code to make another weight of the generated font "
        "(`glyph2vec.models.family.WeightShiftModel`; the analogy it replaced is the same module's `weight_offset`).", "",
        "## Data", "",
        f"The shipped transfer model's bank of training codes (`transfer.pt`, `transfer_bank.tsv`): every ordered pair "
        f"of two weights of one training family and slant ({train.get('pairs', '?')} pairs), every one of its "
        f"{cfg['chars']} letters. No val or other fonts.", "",
        "## Model and training", "",
        f"An MLP, {params:,} weights (fp16): the letter's normalised code, a {cfg['char_embed']}-wide letter "
        f"embedding and the two weights / 1000 in, two hidden layers of {cfg['width']} (GELU), the code's move out, "
        f"trained to the move between the family's two fonts (mean squared error in units of each code dimension's "
        f"spread), {cfg['steps']} Adam steps of 512 at {cfg['lr']:g}, seed {cfg['seed']}: "
        f"{train.get('seconds', '?')} s on 2 CPU cores (`python tools/train_weight_shift.py`).", "",
        "Measured in BENCHMARKS.md (\"Families\") on the val families, beside the analogy and the offset rows.", ""]))

if __name__ == "__main__":
    write_model_card(WEIGHTS / "MODEL_CARD.md", read_blob(default_checkpoint()))
    write_transfer_card(WEIGHTS / "TRANSFER_MODEL_CARD.md", default_transfer_checkpoint())
    write_weight_shift_card(WEIGHTS / "WEIGHT_SHIFT_MODEL_CARD.md", read_blob(default_weight_shift_checkpoint()))
    print("wrote", WEIGHTS / "MODEL_CARD.md", WEIGHTS / "TRANSFER_MODEL_CARD.md", "and",
          WEIGHTS / "WEIGHT_SHIFT_MODEL_CARD.md")
