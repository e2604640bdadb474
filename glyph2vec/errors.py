"""The one base type of the errors a user can cause; the CLI catches it once and prints one line."""


class Glyph2vecError(Exception):
    """Bad input, output or configuration; the message names the file and the problem."""
