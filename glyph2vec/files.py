"""Files: the one naming rule of glyph files (read by vectorize and style-transfer, written by every
writer), the output-path rule (nothing overwritten without ``--force``, folders checked before any
work), and atomic writes of a file and of a folder of files.

Reading, a file stem names a character as ``A``, ``a``, ``U+0041``, ``uni0041`` or, in the UFO
convention for case-insensitive disks, ``A_`` (a capital followed by an underscore).
Writing, the stem is ``A_`` for a capital, the character itself for a lowercase letter or digit,
and ``U+XXXX`` for anything else: no two characters share a name, even on a disk that ignores case.
"""

from __future__ import annotations

import os
import re
import tempfile
import shutil
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError

_CODE_POINT = re.compile(r"^(?:U\+|u\+|uni|u)([0-9A-Fa-f]{4,6})$")
_UFO_CAPITAL = re.compile(r"^([A-Z])_$")


def split_font_path(path) -> tuple[Path, int]:
    """A dataset's font path, ``file`` or ``file#index`` (a face of a collection) -> (file, face index)."""
    file, _, index = str(path).partition("#")
    return Path(file), int(index or 0)


def char_from_stem(stem: str) -> str | None:
    """'A' / 'A_' / 'U+0041' / 'uni0041' -> 'A'; 'a' -> 'a'; anything else -> None. A name decomposed
    (NFD, as macOS may store ``é``) reads as its composed letter."""
    import unicodedata

    stem = unicodedata.normalize("NFC", stem)
    if len(stem) == 1 and stem.isprintable() and not stem.isspace():
        return stem
    m = _UFO_CAPITAL.match(stem)
    if m:
        return m.group(1)
    m = _CODE_POINT.match(stem)
    if m:
        cp = int(m.group(1), 16)
        if cp <= 0x10FFFF:
            ch = chr(cp)
            return ch if ch.isprintable() and not ch.isspace() else None
    return None


def char_from_filename(path) -> str | None:
    return char_from_stem(Path(path).stem)


def file_stem(ch: str) -> str:
    """A file stem for one character that cannot clash with another's on a case-insensitive disk."""
    if not isinstance(ch, str) or len(ch) != 1:
        raise InputError(f"{ch!r}: not one character (a glyph's file is named by key_stem)")
    if ch.isascii() and ch.isupper():
        return f"{ch}_"
    if ch.isascii() and (ch.islower() or ch.isdigit()):
        return ch
    return f"U+{ord(ch):04X}"


#: The longest stem a glyph's file may have (file systems take 255 bytes a name; room for a suffix).
MAX_STEM = 200
#: The letters a glyph's file stem is made of: no separator, no drive, nothing a shell or a disk reads.
_STEM_ALPHABET = re.compile(r"^[A-Za-z0-9_+][A-Za-z0-9_+.]*$")


def key_stem(key: str) -> str:
    """The file stem of a glyph key (:mod:`glyph2vec.charsets`): a character's :func:`file_stem`; a
    ligature's letters' stems joined by ``_`` (``f_i``); an alternate's with ``.alt1`` after it.

    The one way a glyph key becomes a file name, for every writer: whatever the key (an absolute path,
    ``../..``, capitals, any script), the stem is made of ASCII letters, digits, ``_ + .`` only, never
    starts with a dot and holds no separator, so a file named by it stays in its folder. A key that is
    not a glyph key, or whose stem would be over :data:`MAX_STEM` long, raises :class:`InputError`."""
    from .charsets import is_glyph_key, key_sample, key_text

    if not is_glyph_key(key):
        raise InputError(f"glyph key {key!r} is not a character, a ligature's characters, or either with a "
                         "sample number ('a 1')")
    text, sample = key_text(key), key_sample(key)
    stem = file_stem(text) if len(text) == 1 else "_".join(file_stem(c) for c in text)
    stem = stem if sample == 0 else f"{stem}.alt{sample}"
    if len(stem) > MAX_STEM:
        raise InputError(f"glyph key {key[:20]!r}...: its file name would be {len(stem)} characters long "
                         f"(at most {MAX_STEM})")
    if not _STEM_ALPHABET.match(stem) or ".." in stem:  # cannot happen by the rule above; kept as the guard
        raise InputError(f"glyph key {key!r}: no safe file name")
    return stem


def glyph_file(folder, key: str, suffix: str) -> Path:
    """``folder/<key_stem(key)><suffix>``: the file of a glyph in a folder of glyph files (SVGs, PNGs),
    which lies in ``folder`` whatever the key."""
    return Path(folder) / f"{key_stem(key)}{suffix}"


def write_atomic(path, data: bytes | str) -> None:
    """Write a file so that it is either the old one or the complete new one (:func:`atomic_file`)."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    with atomic_file(path) as f:
        f.write(raw)


@contextmanager
def atomic_file(path):
    """A binary file to write ``path`` through, atomically: a temporary file in the same folder, flushed
    to disk and renamed over ``path`` when the block ends; an error or a stop inside the block removes
    it and leaves ``path`` as it was. The one atomic write of every writer."""
    path = Path(path)
    sweep_stale(path)
    fd, tmp = tempfile.mkstemp(prefix=staging_prefix(path), suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private (0600); give it what open() would
        with os.fdopen(fd, "wb") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


# --------------------------------------------------------------------------- output paths


def refuse_overwrite(path: Path, force: bool) -> None:
    """The one overwrite rule: nothing that exists is written over without ``force``."""
    if Path(path).exists() and not force:
        raise InputError(f"{path}: already exists (use --force to overwrite)")


def unique_paths(paths) -> list[Path]:
    """The paths in order, each file once: a file given twice, or by a link and by its name, is kept at
    its first mention."""
    out, seen = [], set()
    for p in paths:
        key = os.path.normcase(os.path.realpath(p))
        if key not in seen:
            seen.add(key)
            out.append(Path(p))
    return out


def refuse_inputs_as_outputs(outputs, inputs) -> None:
    """Outputs that would write over their own inputs are refused before any work: an output that is an
    input, holds one (a folder written into that an input lies in) or lies inside an input folder (where
    a rerun would read it back). ``None`` entries are skipped; links are resolved first."""
    resolved_inputs = [(i, os.path.realpath(i), Path(i).is_dir()) for i in inputs if i is not None]
    for o in outputs:
        if o is None:
            continue
        ro = os.path.realpath(o)
        for i, ri, is_dir in resolved_inputs:
            if ro == ri:
                raise InputError(f"{o}: is the input {i} (write the output elsewhere)")
            if is_within(ri, ro):
                raise InputError(f"{o}: holds the input {i} (write the output elsewhere)")
            if is_dir and is_within(ro, ri):
                raise InputError(f"{o}: lies inside the input folder {i}, where a later run would read it back "
                                 "(write the output elsewhere)")


def is_within(path: str, folder: str) -> bool:
    """Whether ``path`` lies inside ``folder`` (both resolved: :func:`os.path.realpath`), the folder itself
    not counted; paths on other drives (Windows) are not inside."""
    try:
        return path != folder and os.path.commonpath([path, folder]) == folder
    except ValueError:  # other drives (Windows)
        return False


def check_writable(path: Path, force: bool) -> None:
    """An output file (or a UFO folder) may be written: not a plain folder, not there already
    (unless ``force``: :func:`refuse_overwrite`), in a folder that exists and is writable."""
    path = Path(path)
    if path.is_dir() and path.suffix.lower() != ".ufo":  # a UFO is a folder
        raise InputError(f"{path}: a folder; give a file name")
    refuse_overwrite(path, force)
    if not path.parent.exists():
        raise InputError(f"{path}: the folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK):
        raise InputError(f"{path}: the folder {path.parent} is not writable")


def make_output_dir(path: Path) -> None:
    """A folder to write into: made (with its parents) unless there, refused when it is a file or
    not writable."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{path}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK):
        raise InputError(f"{path}: the folder is not writable")


def plan_names(paths: list[Path]) -> tuple[list[tuple[Path, str | None, str]], list[str]]:
    """Each input's (path, character or None, output stem), and the inputs refused because their output
    name would clash (case-insensitively) with an earlier input's. Stems come from the naming rule,
    or from the input's own file name with anything unsafe replaced, so they cannot leave the folder."""
    plan, clashes, taken = [], [], {}
    for p in paths:
        ch = char_from_filename(p)
        stem = file_stem(ch) if ch is not None else safe_stem(Path(p).stem)
        key = stem.casefold()
        if key in taken:
            clashes.append(f"{p}: would write the same {stem}.svg as {taken[key]} (skipped)")
            continue
        taken[key] = p
        plan.append((Path(p), ch, stem))
    return plan, clashes


def safe_stem(name: str) -> str:
    """A file name's stem with anything that is not ASCII letters, digits, ``-``, ``_`` or ``+``
    replaced, so that it cannot leave its folder or clash by case-folding of other scripts."""
    out = "".join(c if (c.isascii() and (c.isalnum() or c in "-_+")) else "_" for c in name)
    return out[:120] or "_"


def refuse_existing(targets: list[Path], force: bool) -> None:
    """Files about to be written into a folder (which may not exist yet): :func:`refuse_overwrite`
    for each, before any is written."""
    for t in targets:
        refuse_overwrite(t, force)


def png_bytes(a) -> bytes:
    """An 8-bit array (H, W) as PNG bytes, for :func:`write_atomic`."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format="PNG")
    return buf.getvalue()


def check_output_dir(path: Path) -> None:
    """A folder that a job will write into (at the end, :func:`staged_folder`) can be: not a file,
    in a folder that exists or can be made, writable; checked before any work, creating nothing."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    existing = path
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"{path}: cannot create the folder ({existing} is a file)")
    if not os.access(existing, os.W_OK):
        raise InputError(f"{path}: the folder {existing} is not writable")


@contextmanager
def staged_folder(path):
    """Write a folder of files atomically: yields a staging folder beside ``path`` (on the same disk)
    to write every file into; when the block ends, a new folder is renamed into place, or, where
    ``path`` already holds files, each staged file replaces its namesake there (each one a rename,
    so the folder holds the old file or the complete new one; other files in it are kept). An error
    or an interruption inside the block removes the staging folder and leaves ``path`` as it was."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    parent = path.parent
    make_output_dir(parent)
    sweep_stale(path)
    stage = Path(tempfile.mkdtemp(prefix=staging_prefix(path), suffix=".partial", dir=parent))
    try:
        yield stage
        if not path.exists():
            os.chmod(stage, 0o777 & ~_umask())
            os.rename(stage, path)
            return
        for item in sorted(stage.rglob("*")):
            target = path / item.relative_to(stage)
            if item.is_dir():
                target.mkdir(exist_ok=True)
            else:
                os.replace(item, target)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


class LockedError(InputError):
    """Another process holds a lock this one needs (another batch writing into the same folder)."""


@contextmanager
def held_lock(path, shared: bool = False, holder: str = "another process", where=None):
    """Hold a lock file for the block: exclusive, or ``shared`` with other shared holders (POSIX; on
    Windows a shared lock is not taken, only exclusive ones are). The operating system drops the lock
    when its process ends however it ends, so a lock left by a killed process is simply taken over.
    A lock held elsewhere raises :class:`LockedError` at once (naming the holder's pid where it wrote
    one) and ``where`` (the folder the lock guards; default: the lock file's), rather than waiting."""
    path = Path(path)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        if not _try_lock(fd, shared):
            pid = _read_pid(path)
            raise LockedError(f"{where or path.parent}: {holder}{f' (pid {pid})' if pid else ''} is writing here; "
                              "wait for it to end, or write elsewhere")
        if not shared:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(fd)  # closing the file drops the lock


def _try_lock(fd: int, shared: bool) -> bool:
    """Take an advisory lock on an open file without waiting: ``flock`` on POSIX systems (Linux, macOS, the
    BSDs), shared or exclusive; on Windows ``msvcrt.locking`` of its first byte, exclusive only (a shared
    lock is not taken there)."""
    if os.name == "nt":
        if shared:
            return True
        import msvcrt

        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False
    import fcntl  # POSIX, macOS included (not on Windows, handled above)

    try:
        fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False


def _read_pid(path: Path) -> int | None:
    try:
        text = path.read_text(encoding="ascii").strip()
    except (OSError, UnicodeDecodeError):
        return None
    return int(text) if text.isdigit() else None


def staging_prefix(path: Path) -> str:
    """The name a staging file or folder beside ``path`` starts with: ``.<name>.<pid>.``, so that one left
    by a process that was killed (SIGKILL, a power cut) can be told and swept (:func:`sweep_stale`)."""
    return f".{Path(path).name}.{os.getpid()}."


def sweep_stale(path: Path) -> None:
    """Remove the staging files and folders beside ``path`` left by processes that have died (POSIX;
    elsewhere nothing is swept). A live process's staging is never touched."""
    path = Path(path)
    if os.name != "posix" or not path.parent.is_dir():
        return
    head = f".{path.name}."
    try:
        names = [e.name for e in os.scandir(path.parent) if e.name.startswith(head)]
    except OSError:
        return
    for name in names:
        pid = name[len(head):].split(".", 1)[0]
        if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
            target = path.parent / name
            shutil.rmtree(target, ignore_errors=True) if target.is_dir() else _unlink_quietly(target)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def _unlink_quietly(path: Path) -> None:
    try:
        path.unlink()
    except OSError:
        pass


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask
