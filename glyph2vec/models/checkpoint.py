"""Checkpoint I/O for every model kind: versioned, plain tensors and dicts, ``weights_only`` loads.

A checkpoint records its model's ``kind`` (the class attribute of the model) and its config
as a dict; the caller says which model class it expects, so no registry of names is needed.
"""

from __future__ import annotations

import io
import warnings
from dataclasses import asdict, fields

import torch
import torch.nn as nn

from ..errors import Glyph2vecError
from ..files import write_atomic

CHECKPOINT_FORMAT_VERSION = 1


class CheckpointError(Glyph2vecError):
    """A checkpoint is missing, unreadable, of another kind or version, or does not fit its model."""


def save_checkpoint(path, model: nn.Module, extra: dict, half: bool = False) -> None:
    """Versioned checkpoint written atomically: plain dicts and tensors only (loads with weights_only=True)."""
    from .. import __version__

    state = {k: (v.half() if half and v.is_floating_point() else v).cpu() for k, v in model.state_dict().items()}
    blob = {"format_version": CHECKPOINT_FORMAT_VERSION, "glyph2vec_version": __version__, "kind": model.kind,
            "config": asdict(model.cfg), "state_dict": state, **extra}
    buf = io.BytesIO()
    torch.save(blob, buf)
    write_atomic(path, buf.getvalue())  # the one atomic write (flushed to disk, then renamed)


def read_blob(path, map_location="cpu") -> dict:
    """The checkpoint's dict, loaded with ``weights_only=True`` (a pickle carrying code is refused)."""
    try:
        with warnings.catch_warnings():  # torch warns about pickle protocols of refused files
            warnings.simplefilter("ignore")
            blob = torch.load(path, map_location=map_location, weights_only=True)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint") from None
    except IsADirectoryError:
        raise CheckpointError(f"{path}: a folder, not a checkpoint file") from None
    except Exception as exc:  # noqa: BLE001 - torch raises many kinds for a bad file
        raise CheckpointError(f"{path}: not a loadable checkpoint ({type(exc).__name__})") from None
    if not isinstance(blob, dict):
        raise CheckpointError(f"{path}: not a glyph2vec checkpoint")
    return blob


def load_checkpoint(path, cls, map_location="cpu") -> tuple[nn.Module, dict]:
    """Load a checkpoint of model class ``cls`` (e.g. ``ReconModel``), or of any class of a tuple of
    them (the one whose ``kind`` the checkpoint records): (model in eval mode, the blob)."""
    blob = read_blob(path, map_location)
    classes = cls if isinstance(cls, tuple) else (cls,)
    cls = next((c for c in classes if blob.get("kind") == c.kind), None)
    if cls is None:
        raise CheckpointError(f"{path}: not a glyph2vec {' or '.join(c.kind for c in classes)} checkpoint")
    version = blob.get("format_version")
    if version != CHECKPOINT_FORMAT_VERSION:
        newer = isinstance(version, int) and version > CHECKPOINT_FORMAT_VERSION
        raise CheckpointError(f"{path}: checkpoint format {version}, expected {CHECKPOINT_FORMAT_VERSION}"
                              + (" (written by a newer glyph2vec)" if newer else ""))
    cfg = blob.get("config")
    names = {f.name for f in fields(cls.Config)}
    if not isinstance(cfg, dict) or not set(cfg) <= names:
        extra = sorted(set(cfg) - names) if isinstance(cfg, dict) else []
        raise CheckpointError(f"{path}: the model config has unknown fields {extra}")
    try:
        model = cls(cls.Config(**cfg))
        state = blob["state_dict"]
        model.load_state_dict({k: v.float() for k, v in state.items()})
    except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as exc:
        raise CheckpointError(f"{path}: the weights do not fit a {cls.kind} model "
                              f"({type(exc).__name__}: {str(exc).splitlines()[0][:120]})") from None
    model.eval()
    return model, blob


def slim_checkpoint(src, dst, cls) -> dict:
    """Copy a training checkpoint for shipping: fp16 weights, configs, step and history (and a
    ``training_cost`` record of all stages, where one was attached); no optimiser."""
    model, blob = load_checkpoint(src, cls)
    keep = {k: blob[k] for k in ("train_config", "step", "best_ssim", "history", "training_cost") if k in blob}
    save_checkpoint(dst, model, keep, half=True)
    return keep
