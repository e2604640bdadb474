"""``python -m glyph2vec`` (and ``torchrun -m glyph2vec train ...``), and the ``glyph2vec`` command's
entry point: the command line, with a stop (Ctrl-C, SIGTERM, SIGHUP) while it is still starting
reported as any other."""

import sys


def run() -> None:
    from .interrupts import exit_status, stops_raised

    with stops_raised():  # from the first moment: a scheduler's SIGTERM during start-up is a stop too
        try:
            from .cli import main
        except KeyboardInterrupt as exc:  # during start-up, before the command line can report it itself
            sys.stderr.write("interrupted\n" if exit_status(exc) == 130 else f"stopped ({exc.name})\n")
            sys.exit(exit_status(exc))
        main()


if __name__ == "__main__":
    run()
