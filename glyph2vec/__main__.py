"""``python -m glyph2vec`` (and ``torchrun -m glyph2vec train ...``), and the ``glyph2vec`` command's
entry point: the command line, with a stop (Ctrl-C, SIGTERM, SIGHUP) while it is still starting
reported as any other."""

import gc
import sys


def run() -> None:
    from .interrupts import exit_status, stops_raised

    with stops_raised():  # from the first moment: a scheduler's SIGTERM during start-up is a stop too
        try:
            from .cli import main
        except KeyboardInterrupt as exc:  # during start-up, before the command line can report it itself
            sys.stderr.write("interrupted\n" if exit_status(exc) == 130 else f"stopped ({exc.name})\n")
            sys.exit(exit_status(exc))
        try:
            main()
        finally:
            # the command's work is written and closed: what it built (torch's, scipy's and the job's
            # objects) is left to the process's end rather than to the collector's last passes over it
            # at shutdown (BENCHMARKS.md, "Start-up and whole runs": 0.2-0.3 s of every run)
            gc.freeze()


if __name__ == "__main__":
    run()
