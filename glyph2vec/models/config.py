"""The configurations of every model kind, one dataclass each with a comment per field: what a
checkpoint carries and what ``train``'s options default to. torch-free, so that the command line
reads its defaults without importing torch."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ConfigError

#: The character set of the shipped models, in order: A-Z a-z 0-9.
ALNUM = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"

#: Training fields: the exact min/max through a sigmoid, the same as an approximate
#: distance in pixels through a sigmoid, and the paper's relaxed sum.
FIELDS = ("exact", "distance", "relaxed")


@dataclass
class ReconConfig:
    v: int = 16  # primitives per glyph
    p: int = 6  # curves per primitive
    canvas: int = 64  # input image side in pixels
    width: int = 32  # channels of the first ResNet stage (the paper's ResNet-18: 64)
    blocks: tuple = (1, 1, 1, 1)  # residual blocks per stage (the shipped models'; ResNet-18: 2, 2, 2, 2;
    #   docs/TRAINING_NOTES.md compares them)
    latent: int = 256  # size of z
    hidden: int = 256  # width of the two M_param layers
    field: str = "exact"  # training field, one of FIELDS: "exact" = sigmoid(sharpness * min/max),
    #   "distance" = sigmoid(DISTANCE_SLOPE * distance in pixels), "relaxed" = the paper's SDF+
    sharpness: float = 20.0  # occupancy = sigmoid(sharpness * SDF) in the exact field
    lines_only: bool = False  # zero quadratic coefficients ("w/o curves" ablation)
    init_radius: float = 0.22  # initial primitives: hexagons of this radius on a grid
    init_spread: float = 0.5  # spacing of that grid, in field units
    head_gain: float = 0.05  # scale of the last layer's initial weights around the init bias
    # Relaxed field start: with the paper's sigma ~ 10 and W = 1 the clamp saturates everywhere
    # (measured: 0% of the canvas in (0.02, 0.98)); these values put ~40% in the linear range.
    sigma_init: float = 0.7  # initial sigma_ij of the relaxed field
    weight_init: float = 0.2  # initial W_i of the relaxed field (L_W pulls it towards 1)

    def __post_init__(self):
        self.blocks = tuple(self.blocks)
        if self.field not in FIELDS:
            raise ConfigError(f"field must be one of {', '.join(FIELDS)}, got {self.field!r}")


@dataclass
class TransferConfig:
    recon: ReconConfig = field(default_factory=lambda: ReconConfig(field="distance"))  # E_I, M_param, the field
    chars: str = ALNUM  # the character set, in order: C has one class per character
    style: int = 128  # size of the style vector f
    content: int = 128  # size of the content vector h (style + content = recon.latent)
    mlp_width: int = 256  # width of the M_sep and M_merge layers
    sep_layers: int = 2  # fully connected layers of M_sep (the paper: 2)
    merge_layers: int = 3  # fully connected layers of M_merge (the paper: 3)
    disentangle: bool = True  # False: the "w/o disentanglement" ablation (style and content images
    #   stacked as two channels into one encoder, z -> M_param directly)
    classifier: bool = True  # False: the "w/o auxiliary classifier" ablation (no C, no L_cate)
    classifier_width: int = 16  # channels of C's first stage
    classifier_size: int = 32  # C reads glyphs average-pooled to this side; L_cate renders the output at it
    lambda_cont: float = 0.1  # weight of L_cont (the paper's)
    lambda_style: float = 0.1  # weight of L_style
    lambda_latent: float = 0.1  # weight of L_latent
    lambda_cate: float = 0.05  # weight of L_cate
    content_font: str = "gf-abeezee-400-normal.ttf"  # file name of the content font in the training data
    content_share: float = 0.5  # share of training triplets whose content reference is the content font
    #   (the others use a random training font, as the paper does)
    frozen_base: bool = False  # True: E_I and M_param stay as warm-started (frozen, BatchNorm statistics
    #   too) and training reads the training glyphs' codes z, computed once, instead of encoding
    #   three images a step: M_sep, M_merge and C learn in the reconstruction model's latent space
    latent_pretrain_steps: int = 0  # with frozen_base, after a warm start: steps of M_sep/M_merge on the
    #   latent terms alone (L_latent + L_cont + L_style on the codes, no rendering) before the full loss

    def __post_init__(self):
        if isinstance(self.recon, dict):
            self.recon = ReconConfig(**self.recon)
        if self.style + self.content != self.recon.latent:
            raise ConfigError(f"style {self.style} + content {self.content} must equal the latent {self.recon.latent}")
        if len(set(self.chars)) != len(self.chars) or not self.chars:
            raise ConfigError("chars must be a non-empty string of distinct characters")


@dataclass
class LatentTransferConfig:
    recon: ReconConfig = field(default_factory=lambda: ReconConfig(field="distance"))  # E_I, M_param (frozen)
    chars: str = ALNUM  # the character set, in order (the bank holds every font's code of each)
    ref_chars: str = ALNUM[:26]  # letters a training reference is drawn from (the judged use: a capital)
    neighbours: int = 4  # K: bank fonts retrieved per reference
    bank_dims: int = 64  # principal components of the codes kept in the bank (99% of their variance at 64)
    width: int = 512  # hidden width of the correction MLP
    layers: int = 3  # hidden layers of the correction MLP
    char_embed: int = 64  # size of the reference-letter and target-letter embeddings
    ref_noise: float = 0.3  # training: Gaussian noise on the reference's code, in each dimension's spread
    #   (a training font's own code would otherwise let the MLP recall the font instead of generalising)
    dropout: float = 0.1  # training: dropout after each hidden layer but the last
    classifier_width: int = 16  # channels of C's first stage (as the disentangled model's C)
    classifier_size: int = 32  # C reads glyphs average-pooled to this side
    classifier_chars: str = ""  # the characters C tells apart, in order ("": chars); a base's classifier is
    #   kept as it was trained, so a model drawing more characters than its base reads the base's
    lambda_image: float = 0.0  # weight of L_rec: the decoded prediction against the target glyph's pixels,
    #   through the frozen M_param and the training field (a short fine-tune; 0: codes alone)

    def __post_init__(self):
        if isinstance(self.recon, dict):
            self.recon = ReconConfig(**self.recon)
        if not self.ref_chars or any(c not in self.chars for c in self.ref_chars):
            raise ConfigError(f"ref_chars {self.ref_chars!r} must be characters of chars {self.chars!r}")


@dataclass
class WeightShiftConfig:
    latent: int = 256  # code size (the reconstruction model's latent)
    chars: int = 62  # letters the codes are of (the transfer model's set, in its order)
    width: int = 512  # hidden width of the MLP (two hidden layers)
    char_embed: int = 16  # letter embedding size
    steps: int = 3000  # training steps (Adam) on the bank's pairs of a family's weights
    batch: int = 512  # (pair, letter) samples a step
    lr: float = 1e-3  # Adam learning rate
    seed: int = 0  # sampling seed of training


@dataclass
class VAEConfig:
    canvas: int = 64  # image side in pixels
    width: int = 32  # channels of the first encoder stage; the decoder mirrors it
    blocks: tuple = (1, 1, 1, 1)  # residual blocks per encoder stage
    latent: int = 256  # size of z
    beta: float = 1e-3  # weight of the KL term against the per-pixel L2

    def __post_init__(self):
        self.blocks = tuple(self.blocks)
