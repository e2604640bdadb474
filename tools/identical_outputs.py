"""Every path's outputs, written into one folder with their SHA-256s listed, so that two versions of
glyph2vec (before and after a change that must not change outputs) can be compared file by file: the
README font, a folder, the sheet, a template, a family, the variable font, a batch and export of a UFO.

    python tools/identical_outputs.py OUT            (then: diff OUT-before/sha256.txt OUT-after/sha256.txt)
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parent.parent
EX = ROOT / "examples"


def _content(p: Path) -> bytes:
    """What a file holds that a version writes, less what differs from one run or checkout to the next: a
    variable font's head times (ufo2ft stamps its build time) and a UFO's lib entry of the references'
    absolute paths."""
    if p.name.endswith("-VF.ttf"):
        import io

        from fontTools.ttLib import TTFont

        font = TTFont(str(p), recalcTimestamp=False)
        font["head"].created = font["head"].modified = 0
        buf = io.BytesIO()
        font.save(buf)
        return buf.getvalue()
    if p.name == "lib.plist":
        import plistlib

        lib = plistlib.loads(p.read_bytes())
        lib.get("org.glyph2vec", {}).pop("references", None)
        return plistlib.dumps(lib)
    return p.read_bytes()


def main(out: Path) -> None:
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    g2v = [sys.executable, "-m", "glyph2vec", "-q"]
    folder = out / "folder-in"
    folder.mkdir()
    for c in "ABHNOR":
        shutil.copy(EX / "abeezee" / f"{c}.png", folder / f"{c}.png")
    batch = out / "batch-in"
    for name, src in (("one", EX / "abeezee" / "H.png"), ("two", EX / "reference" / "R.png")):
        (batch / name).mkdir(parents=True)
        shutil.copy(src, batch / name / "R.png" if name == "two" else batch / name / "H.png")
    runs = [
        ["style-transfer", EX / "reference" / "R.png", "-o", out / "readme.ttf", "--svg-dir", out / "readme-svg"],
        ["vectorize", folder, "-o", out / "folder-svg", "--font", out / "folder.ttf"],
        ["vectorize", EX / "sheet" / "abeezee-sheet.jpg", "-o", out / "sheet-svg", "--font", out / "sheet.ttf"],
        ["vectorize", *sorted((EX / "template").glob("page-*.jpg")), "-o", out / "template-svg", "--font",
         out / "template.ttf"],
        ["style-transfer", EX / "reference" / "R.png", "-o", out / "family", "--weights", "300,700"],
        ["style-transfer", EX / "reference" / "R.png", "-o", out / "variable", "--weights", "300,700", "--variable"],
        ["style-transfer", "--each", batch, "-o", out / "batch", "--chars", "HOna"],
        ["style-transfer", EX / "reference" / "R.png", "-o", out / "readme.ufo", "--chars", "HOna"],
        ["export", out / "readme.ufo", "-o", out / "from-ufo.ttf"],
    ]
    for args in runs:
        subprocess.run(g2v + [str(a) for a in args], check=True)
    lines = []
    for p in sorted(out.rglob("*")):
        if p.is_file() and "-in" not in p.relative_to(out).parts[0] and p.name not in ("sha256.txt", "summary.csv"):
            if ".glyph2vec-batch" in p.parts or p.suffix == ".designspace":
                continue  # the batch's records hold times; a designspace names its folder's absolute paths
            lines.append(f"{hashlib.sha256(_content(p)).hexdigest()}  {p.relative_to(out)}")
    (out / "sha256.txt").write_text("\n".join(lines) + "\n")
    print(f"{len(lines)} files: {out / 'sha256.txt'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
