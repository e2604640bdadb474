"""Write docs/ARCHITECTURE.md from the package itself: each folder (a layer) with its ``__init__``'s first
sentence, each module with its docstring's first sentence, in the order imports run (tests/test_layout.py
checks that they point one way and that this page lists every module).

    python tools/architecture.py
"""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "glyph2vec"
#: Folders from the ground up (the order of tests/test_layout.py's layers).
ORDER = ["", "shapes", "outlines", "images", "fonts", "models", "learning", "jobs"]
TITLES = {"": "the ground and the shell (`glyph2vec/`)"}


def first_sentence(path: Path) -> str:
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    para = " ".join(doc.split("\n\n")[0].split())
    m = re.match(r"(.+?\.)(\s|$)", para)  # the first sentence (``e.g.`` does not end one)
    text = m.group(1) if m and not m.group(1).endswith("e.g.") else para
    return text.replace("|", "/").rstrip(".") + "."


def main() -> None:
    lines = ["# Architecture", "",
             "Written by `python tools/architecture.py` from the package's own docstrings. Each folder is a "
             "layer; a module imports from lower layers and from its own folder only (tested: "
             "`tests/test_layout.py`):", "",
             "```",
             "cli, options  ->  jobs  ->  learning  ->  models  ->  images, fonts  ->  outlines  ->  shapes  ->  ground",
             "```", "",
             "`models` stands on `shapes` and the ground alone. Import from the submodules "
             "(`from glyph2vec.outlines.fit import glyph_outline`); the folders' `__init__` files import "
             "nothing, so reading a configuration or answering `--help` costs no torch.", "",
             "**The outline pipeline** (`outlines/pipeline.py`, one chain for every writer). A glyph arrives as a "
             "field: a model's curves (`shapes/`) or a drawing followed by `images/follow.py`. Under one "
             "`OutlineSettings` (`outlines/policy.py`, resolved once for the source), a model's stem letters "
             "have their stems evened by the level their field is outlined at (`outlines/stems.py`); each "
             "glyph's zero level is traced and cleaned (`shapes/contours.py`) and fitted with quadratic splines "
             "(`outlines/fit.py` over `outlines/bezier.py`, in outline workers when there are many); a glyph "
             "with more pieces or fewer counters than its letter is mended where its field shows the way "
             "(`outlines/mend.py`, counting with `outlines/topology.py`); the font is tidied as one "
             "(`outlines/tidy.py`: zones, straight lines, stems), unless the tidy step would break a glyph's "
             "topology; style-transfer then draws the references' corners (`outlines/corners.py`), and a "
             "family's masters are made point-compatible (`outlines/masters.py`). What comes out is a "
             "`GlyphOutline` (`outlines/outline.py`) that every writer in `fonts/` takes. To change how stems "
             "are evened, open `outlines/stems.py`; how a glyph is fitted, `outlines/fit.py`; what a tidy "
             "font looks like, `outlines/tidy.py`.", ""]
    for folder in ORDER:
        where = PKG / folder
        init = where / "__init__.py"
        title = TITLES.get(folder, f"`{folder}/`")
        lines += [f"## {title}", ""]
        if folder:
            lines += [first_sentence(init), ""]
        lines += ["| module | what it is for |", "|---|---|"]
        for path in sorted(where.glob("*.py")):
            if path.name == "__init__.py" and folder:
                continue
            name = str(path.relative_to(PKG))
            lines.append(f"| `{name}` | {first_sentence(path)} |")
        lines.append("")
    lines += ["## Beside the package", "",
              "- `benchmarks/`: `make bench`, one module a part; writes BENCHMARKS.md and nothing into the package.",
              "- `tools/`: one-off scripts that write the package's data files (`char_metrics.json`, "
              "`weights/transfer_bank.tsv`, the model cards, this page).",
              "- `tests/`: `make test` (fixtures built in the tests or checked in under `tests/data/`).",
              "- `docs/`: this page, the coordinate convention, training, and the training notes."]
    out = ROOT / "docs" / "ARCHITECTURE.md"
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
