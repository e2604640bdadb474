"""Networks that predict curve parameters ``P`` (and the VAE baseline), one module per model kind.

* :mod:`.blocks` -- the shared encoder blocks; :mod:`.checkpoint` -- checkpoint I/O;
  :mod:`.base` -- what the one training loop hands a model;
* :mod:`.recon` -- image -> curves (representation learning);
* :mod:`.vae` -- the pixel baseline;
* :mod:`.transfer` -- one-shot style transfer (disentangled encoder + character classifier);
* :mod:`.latent` -- one-shot style transfer in the latent space (retrieval + a learned correction).
"""

from .base import SHARED_BATCH_KEYS, TrainData, shard_batch
from .checkpoint import CHECKPOINT_FORMAT_VERSION, CheckpointError, load_checkpoint, save_checkpoint, slim_checkpoint
from .recon import DISTANCE_SLOPE, FIELDS, ReconConfig, ReconModel, tau_at
from .transfer import ALNUM, TransferConfig, TransferModel
from .latent import LatentTransferConfig, LatentTransferModel
from .vae import VAE, VAEConfig

__all__ = ["TrainData", "SHARED_BATCH_KEYS", "shard_batch", "CHECKPOINT_FORMAT_VERSION", "CheckpointError", "load_checkpoint", "save_checkpoint",
           "slim_checkpoint", "DISTANCE_SLOPE", "FIELDS", "ReconConfig", "ReconModel", "tau_at", "ALNUM",
           "TransferConfig", "TransferModel", "LatentTransferConfig", "LatentTransferModel", "VAE", "VAEConfig"]

#: The model kinds that turn references into a font (``style-transfer`` loads either).
TRANSFER_KINDS = (LatentTransferModel, TransferModel)
