"""Fuzzing the loaders: random and mutated image bytes and curves files raise only the user error type."""
import io
import json
import os

from hypothesis import HealthCheck, given, settings, strategies as st
from PIL import Image

from glyph2vec.shapes.curves import CurvesError, load_curves
from glyph2vec.errors import Glyph2vecError
from glyph2vec.images.normalize import measure, read_image

#: Examples per fuzz test: a bounded number in CI; FUZZ_EXAMPLES=10000 for the long run (BENCHMARKS.md).
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "60"))

_buf = io.BytesIO()
Image.new("L", (40, 40), 255).save(_buf, format="PNG")
PNG = _buf.getvalue()
CURVES = json.dumps({"format": "glyph2vec-curves", "format_version": 1, "v": 1, "p": 1,
                     "features": ["x^2", "xy", "y^2", "x", "y", "1"], "convention": {"version": 1},
                     "glyphs": {"A": [[[0, 0, 0, 1, 0, -0.5]]]}})


def _mutate(data: bytes, edits) -> bytes:
    b = bytearray(data)
    for pos, val in edits:
        if b:
            b[pos % len(b)] = val
    return bytes(b)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(st.binary(max_size=300),
                 st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 255)), max_size=8).map(lambda e: _mutate(PNG, e))))
def test_image_bytes_raise_only_user_errors(tmp_path, data):
    path = tmp_path / "g.png"
    path.write_bytes(data)
    try:
        g = read_image(path)
        measure(g, None, str(path))
    except Glyph2vecError:
        pass


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(0, 10_000), st.integers(32, 126)), max_size=6))
def test_curves_files_raise_only_curves_errors(tmp_path, edits):
    path = tmp_path / "c.json"
    path.write_bytes(_mutate(CURVES.encode(), edits))
    try:
        load_curves(path)
    except CurvesError:
        pass
