"""The house: each folder is a layer, and imports point one way (down, or within a folder): the ground
(errors, files, charsets, parallel, optim) <- shapes <- outlines <- images, fonts <- models <- learning <- jobs
<- cli.
Lazy imports inside functions count too. docs/ARCHITECTURE.md lists every module by its first line."""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).parent.parent / "glyph2vec"
#: Each folder's layer; a module may import from lower layers and from its own folder only.
LAYERS = {"": 0, "shapes": 1, "outlines": 2, "images": 3, "fonts": 3, "models": 4, "learning": 5, "jobs": 6}
TOP = {"options": 7, "cli": 7, "__main__": 8}


def _place(path: Path) -> tuple[str, int]:
    rel = path.relative_to(PKG)
    folder = rel.parts[0] if len(rel.parts) > 1 else ""
    return folder, TOP.get(rel.stem, LAYERS[folder]) if folder == "" else LAYERS[folder]


def _imports(path: Path):
    """(line, target module under glyph2vec) of every import in the file, relative ones resolved."""
    rel = path.relative_to(PKG).with_suffix("")
    package = ["glyph2vec", *rel.parts[:-1]]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            if not mod.startswith("glyph2vec"):
                continue
            for alias in node.names:  # `from . import implicit` imports a module
                sub = f"{mod}.{alias.name}"
                yield node.lineno, sub if (PKG.parent / (sub.replace(".", "/") + ".py")).exists() else mod
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("glyph2vec"):
                    yield node.lineno, alias.name


def _layer_of(module: str) -> tuple[str, int]:
    parts = module.split(".")[1:]
    if not parts:
        return "", 0  # the package itself (__version__)
    path = PKG.joinpath(*parts)
    return _place(path / "__init__.py" if path.is_dir() else path.with_suffix(".py"))


MODULES = sorted(p for p in PKG.rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PKG)))
def test_imports_point_one_way(path):
    folder, layer = _place(path)
    wrong = []
    for line, target in _imports(path):
        t_folder, t_layer = _layer_of(target)
        if not (t_layer < layer or (t_folder == folder and t_layer <= layer)):
            wrong.append(f"line {line}: {target}")
    assert not wrong, f"{path.relative_to(PKG)} imports upward or sideways: {wrong}"


def test_models_stand_on_the_shapes_alone():
    for path in (PKG / "models").glob("*.py"):
        for line, target in _imports(path):
            assert _layer_of(target)[0] in ("", "shapes", "models"), (path.name, line, target)


def test_every_module_and_folder_says_its_job_and_is_in_the_architecture():
    doc = (PKG.parent / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    for path in MODULES:
        text = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))
        name = str(path.relative_to(PKG))
        assert text and len(text.split()) >= 4, f"{name} has no docstring saying what it is for"
        listed = f"`{path.parent.name}/`" if path.name == "__init__.py" and path.parent != PKG else f"`{name}`"
        assert listed in doc, f"docs/ARCHITECTURE.md does not list {listed} (python tools/architecture.py)"


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG).with_suffix("")
    return ".".join(["glyph2vec", *rel.parts]).removesuffix(".__init__")


def test_no_module_imports_itself_round_a_circle():
    """No circle of imports, inside a folder either (lazy imports count): a circle is a module doing two
    jobs, one of them another's."""
    graph = {_module_name(p): {t for _, t in _imports(p)} for p in MODULES}
    state, circles = {}, []

    def visit(m, trail):
        state[m] = "open"
        for t in sorted(graph.get(m, ())):
            if t not in graph or t == m:
                continue
            if state.get(t) == "open":
                circles.append(trail[trail.index(t):] + [t])
            elif t not in state:
                visit(t, trail + [t])
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not circles, "import circles: " + "; ".join(" -> ".join(c) for c in circles)
