"""Data, the one training loop and measurements: datasets rendered from fonts, training of every
model kind, evaluation, image metrics, LPIPS and the potrace baseline. Above ``models`` and ``fonts``."""
