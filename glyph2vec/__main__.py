"""``python -m glyph2vec`` (and ``torchrun -m glyph2vec train ...``), and the ``glyph2vec`` command's
entry point: the command line, with a Ctrl-C while it is still starting reported as any other."""

import sys


def run() -> None:
    try:
        from .cli import main
    except KeyboardInterrupt:  # during start-up, before the command line can report it itself
        sys.stderr.write("interrupted\n")
        sys.exit(130)
    main()


if __name__ == "__main__":
    run()
