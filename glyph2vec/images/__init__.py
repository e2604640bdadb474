"""Any picture in, glyphs in the convention out: normalising an image onto the canvas, following an
image's own edge, splitting a sheet of letters. Above ``shapes``."""
