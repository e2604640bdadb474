"""``python -m glyph2vec`` (and ``torchrun -m glyph2vec train ...``), and the ``glyph2vec`` command's
entry point: the command line, with a stop (Ctrl-C, SIGTERM, SIGHUP) while it is still starting
reported as any other, and the process ended without the interpreter's teardown once the command is over."""

import gc
import sys


def _status(code) -> int:
    """An exit status as ``sys.exit`` makes it: None is 0, a number itself, anything else printed and 1."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    sys.stderr.write(f"{code}\n")
    return 1


def _end(status: int) -> None:
    """The command is over and everything it wrote is closed: the exit handlers run (the pools' and
    multiprocessing's), the streams are flushed, and the process ends without the interpreter's teardown
    of what torch, scipy and the job built (``os._exit``; BENCHMARKS.md, "Start-up and whole runs")."""
    import atexit
    import os

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (``| head``) or stream: nothing more can reach it
            pass
    os._exit(status)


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
        except SystemExit as exc:  # how click ends every command, its status in it
            status = _status(exc.code)
        else:
            status = 0
        finally:
            # what the command built is left to the process's end rather than to the collector's last
            # passes over it (an error's traceback path: the process then ends as usual)
            gc.freeze()
    _end(status)


if __name__ == "__main__":
    run()
