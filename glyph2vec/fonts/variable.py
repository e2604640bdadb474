"""A family's variable font: its point-compatible masters (:mod:`glyph2vec.outlines.masters`) written
as UFOs, their designspace and the variable TTF ufo2ft compiles from it."""

from __future__ import annotations


#: STAT's flag for the axis value a style name leaves out (a Regular's).
ELIDABLE = 0x2


def _finish_variable(vf, tag: str, name: str, values: list, style_of, default) -> None:
    """What release checks ask of a variable font beyond what ufo2ft writes: a STAT table naming every
    instance's axis value (the default's elidable), and the smart-dropout 'prep' every written TrueType
    font carries."""
    from fontTools.otlLib.builder import buildStatTable

    from .build import smart_dropout_prep

    buildStatTable(vf, [{"tag": tag, "name": name, "values": [
        {"value": v, "name": style_of(v), "flags": ELIDABLE if v == default else 0} for v in values]}], macNames=False)
    vf["prep"] = smart_dropout_prep()


def write_variable(masters: dict, default_weight: float, folder, family: str, style_of, kern: bool = True,
                   axis: tuple = ("wght", "Weight"), instances: list | None = None) -> dict:
    """Masters {weight: {key: GlyphOutline}} -> in ``folder`` (which exists): one UFO a master, the
    designspace (axis ``wght`` over the masters' weights, the default at ``default_weight``, an instance a
    master) and the variable TTF ufo2ft compiles from it. -> {"designspace": path, "variable": path,
    "masters": [paths]}."""
    from pathlib import Path

    import ufo2ft
    from fontTools.designspaceLib import AxisDescriptor, DesignSpaceDocument, InstanceDescriptor, SourceDescriptor

    from .build import kerning_pairs
    from .metadata import postscript_name
    from .ufo import build_ufo

    folder = Path(folder)
    pairs = kerning_pairs(masters[default_weight]) if kern else {}
    doc = DesignSpaceDocument()
    tag, name = axis
    axis = AxisDescriptor()
    axis.tag, axis.name = tag, name
    axis.minimum, axis.default, axis.maximum = min(masters), default_weight, max(masters)
    doc.addAxis(axis)
    paths = []
    fonts = {}
    for w, outs in sorted(masters.items()):
        ufo = build_ufo(outs, family=family, style=style_of(w), kern=kern, pairs=pairs)
        path = folder / f"{postscript_name(family, style_of(w))}.ufo"
        ufo.save(path, overwrite=True)
        fonts[w] = ufo
        src = SourceDescriptor()
        src.path, src.filename, src.font = str(path), path.name, ufo
        src.familyName, src.styleName, src.location = family, style_of(w), {name: w}
        doc.addSource(src)
        paths.append(path)
    for w in (sorted(masters) if instances is None else instances):
        inst = InstanceDescriptor()
        inst.familyName, inst.styleName, inst.location = family, style_of(w), {name: w}
        inst.postScriptFontName = postscript_name(family, style_of(w))
        doc.addInstance(inst)
    ds_path = folder / f"{postscript_name(family, 'Variable')}.designspace"
    doc.write(str(ds_path))
    vf = ufo2ft.compileVariableTTF(doc)
    _finish_variable(vf, tag, name, [i.location[name] for i in doc.instances], style_of, default_weight)
    vf_path = folder / f"{postscript_name(family, 'VF')}.ttf"
    vf.save(str(vf_path))
    return {"designspace": ds_path, "variable": vf_path, "masters": paths}
