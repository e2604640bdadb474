"""``python -m glyph2vec`` (and ``torchrun -m glyph2vec train ...``): the command line."""

from .cli import main

main()
