"""Write the shipped models' cards (glyph2vec/weights/MODEL_CARD.md, TRANSFER_MODEL_CARD.md) from the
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
from glyph2vec.models.inference import default_checkpoint, default_transfer_checkpoint

WEIGHTS = Path("glyph2vec/weights")

if __name__ == "__main__":
    write_model_card(WEIGHTS / "MODEL_CARD.md", read_blob(default_checkpoint()))
    write_transfer_card(WEIGHTS / "TRANSFER_MODEL_CARD.md", default_transfer_checkpoint())
    print("wrote", WEIGHTS / "MODEL_CARD.md", "and", WEIGHTS / "TRANSFER_MODEL_CARD.md")
