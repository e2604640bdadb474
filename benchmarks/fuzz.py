"""The fuzz tests at length."""

from __future__ import annotations

import os
import subprocess
import sys
import time


def bench_fuzz(lines: list[str], examples: int = 10_000) -> None:
    """The fuzz tests at length (CI runs a few examples of each)."""
    t = time.time()
    env = dict(os.environ, FUZZ_EXAMPLES=str(examples))
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_fuzz.py"],
                       capture_output=True, text=True, env=env)
    tail = (r.stdout.strip().splitlines() or ["(no output)"])[-1]
    lines += ["## Fuzzing", "",
              f"`FUZZ_EXAMPLES={examples} python -m pytest tests/test_fuzz.py`: {examples:,} random and mutated image "
              f"files through `read_image` + `measure`, and {examples:,} mutated curves files through `load_curves` "
              f"({time.time() - t:.0f} s): **{'no exception other than the user error types, no hang' if r.returncode == 0 else 'FAILED'}** "
              f"(pytest: `{tail}`). Found and fixed while building the normaliser: a flat all-black image was taken "
              "for light-on-dark and reported as blank; it is now \"all ink\". CI runs 60 examples of each.", ""]
