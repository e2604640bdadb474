"""The one base type of the errors a user can cause (the CLI catches it once and prints one line), and
the plain counts its messages use."""


def plural(n: int, noun: str) -> str:
    """``1 glyph``, ``2 glyphs``, ``0 rows``: a plain count in a message."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


class Glyph2vecError(Exception):
    """Bad input, output or configuration; the message names the file and the problem."""


class DataMismatchError(Glyph2vecError, ValueError):
    """Datasets, models and configurations that a command was given do not fit each other (other
    characters, other fonts, another target size, a batch that does not split)."""


class OptionError(Glyph2vecError, ValueError):
    """Options that cannot go together, or an option's value that the job cannot take (``--variable``
    without two weights, ``-o`` of a PNG not named .png): a usage error, exit status 2."""


class ConfigError(Glyph2vecError, ValueError):
    """A model or training configuration is impossible (e.g. style + content != latent)."""


class InputError(Glyph2vecError, ValueError):
    """Bad user input (an image, a curves file, a font, an option's value); the message names the file
    and the problem."""


def os_error_line(exc: OSError) -> str:
    """An operating system's error as one line naming the file: ``out/a.ttf: No space left on device``."""
    what = exc.strerror or str(exc) or type(exc).__name__
    names = [n for n in (exc.filename, getattr(exc, "filename2", None)) if n is not None]
    return f"{': '.join(map(str, names))}: {what}" if names else what


def one_line(message: str) -> str:
    """A message as one printable line: a line break or control character inside it (a file or glyph name
    can hold one) is shown escaped (``\\x85``), so an error stays one line naming its file."""
    import unicodedata

    return "".join(c.encode("unicode_escape").decode("ascii") if unicodedata.category(c) in ("Cc", "Zl", "Zp")
                   else c for c in message)
