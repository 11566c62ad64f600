"""The robot's mesh visuals as Foxglove scene entities, so that a log shows them anywhere.

A URDF's ``<mesh>`` visuals name files (``package://`` URIs, paths beside the
URDF) that Foxglove's URDF layer can load only where those files are, and a web
browser never can. :func:`mesh_visuals` reads the visuals, :func:`mesh_scene`
puts each file's bytes into a ``foxglove.SceneUpdate`` (one frame-locked entity
per link, its models embedded; an ``http(s)`` mesh is left as its URL), written
once at the start of the log; :func:`without_meshes` is the URDF that
``/robot_description`` then carries, without the visuals the scene has, so that
the URDF layer draws the rest and does not look for those files. A visual whose
file cannot be embedded stays in the URDF, with a problem naming it. HOAP-3's
URDF has no mesh.
"""

from __future__ import annotations

import math
import os
import urllib.parse
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..plant import package_folder, quaternion_of_rpy

MEDIA_TYPES = {
    ".stl": "model/stl",
    ".obj": "model/obj",
    ".dae": "model/vnd.collada+xml",
    ".glb": "model/gltf-binary",
}
"""The model files Foxglove's ``ModelPrimitive`` draws, by extension."""
GREY = (0.7, 0.7, 0.7, 1.0)
"""The colour of a visual whose URDF gives none."""


class MeshError(ValueError):
    """A mesh visual of the URDF cannot be embedded (the message names the file and why)."""


@dataclass(frozen=True)
class MeshVisual:
    """One ``<visual>`` with a ``<mesh>``: its link, placement in the link, file and look."""

    link: str
    filename: str
    """The mesh's ``filename`` as the URDF writes it."""
    xyz: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    """(x, y, z, w) of the visual's ``rpy``."""
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float] | None
    """The URDF's colour of the visual (``None``: it gives none)."""
    media_type: str
    path: Path | None
    """The file to embed (``None`` for a mesh given by an ``http(s)`` URL)."""
    url: str = ""
    """The ``http(s)`` URL Foxglove fetches the mesh from, when it is one."""


def _numbers(text: str | None, default: tuple[float, ...], where: str) -> tuple[float, ...]:
    """The numbers of an attribute (``default`` when it is absent), as many as it has.

    Raises:
        MeshError: not that many finite numbers.
    """
    if not text:
        return default
    try:
        values = tuple(float(x) for x in text.split())
    except ValueError:
        values = ()
    if len(values) != len(default) or not all(math.isfinite(v) for v in values):
        raise MeshError(f"{where}: expected {len(default)} finite numbers, got {text!r}")
    return values


def _resolve(filename: str, urdf: Path) -> Path:
    """The file a mesh's ``filename`` names: ``package://NAME/...`` from the folder
    ``NAME`` above the URDF (as the plant finds it), ``file://`` URIs (percent-decoded)
    and plain paths from the URDF's folder."""
    if filename.startswith("package://"):
        name, _, rest = filename[len("package://") :].partition("/")
        try:
            return package_folder(urdf, name) / rest
        except ValueError as e:
            raise MeshError(f"{e} (the mesh {filename})") from None
    if filename.startswith("file://"):
        filename = urllib.parse.unquote(filename[len("file://") :])
    return urdf.resolve().parent / filename


def _colours(root: ET.Element, path: Path) -> dict[str, tuple[float, ...]]:
    """The URDF's named colours: its top-level materials and those a visual defines."""
    colours = {}
    for material in (*root.findall("material"), *root.iter("material")):
        colour, name = material.find("color"), material.get("name")
        if colour is not None and name and name not in colours:
            where = f"{path}: material {name} rgba"
            colours[name] = _numbers(colour.get("rgba"), GREY, where)
    return colours


def _visual(
    link: str, visual: ET.Element, path: Path, colours: dict[str, tuple[float, ...]]
) -> MeshVisual | None:
    """The mesh visual ``visual`` of ``link`` (``None``: it is not a mesh).

    Raises:
        MeshError: its file is missing, unreadable or of a type Foxglove does not
            draw, or its numbers are not what URDF says.
    """
    mesh = visual.find("geometry/mesh")
    if mesh is None or not mesh.get("filename"):
        return None
    filename = str(mesh.get("filename"))
    where = f"{path}: link {link}: visual"
    url = filename if filename.startswith(("http://", "https://")) else ""
    file: Path | None = None
    if url:
        suffix = Path(urllib.parse.urlparse(url).path).suffix
    else:
        file = _resolve(filename, path)
        suffix = file.suffix
    media = MEDIA_TYPES.get(suffix.lower())
    if media is None:
        raise MeshError(f"{where}: mesh {filename}: Foxglove draws {sorted(MEDIA_TYPES)}")
    if file is not None and not (file.is_file() and os.access(file, os.R_OK)):
        raise MeshError(f"{where}: mesh file {file} not found or not readable")
    origin = visual.find("origin")
    zero = (0.0, 0.0, 0.0)
    xyz = _numbers(None if origin is None else origin.get("xyz"), zero, f"{where} xyz")
    rpy = _numbers(None if origin is None else origin.get("rpy"), zero, f"{where} rpy")
    w, x, y, z = quaternion_of_rpy(rpy)
    rgba = None
    material = visual.find("material")
    if material is not None:
        colour = material.find("color")
        if colour is not None:
            rgba = _numbers(colour.get("rgba"), GREY, f"{where} rgba")
        else:
            rgba = colours.get(str(material.get("name")))
    scale = _numbers(mesh.get("scale"), (1.0, 1.0, 1.0), f"{where} mesh scale")
    return MeshVisual(
        link=link,
        filename=filename,
        xyz=(xyz[0], xyz[1], xyz[2]),
        quaternion=(x, y, z, w),
        scale=(scale[0], scale[1], scale[2]),
        rgba=None if rgba is None else (rgba[0], rgba[1], rgba[2], rgba[3]),
        media_type=media,
        path=file,
        url=url,
    )


def mesh_visuals(urdf: str | Path, problems: list[str] | None = None) -> list[MeshVisual]:
    """Every mesh visual of the URDF at ``urdf`` that Foxglove can draw, in file order.

    Args:
        urdf: the URDF file.
        problems: where a visual that cannot be embedded is said, and skipped; without
            it, the first such visual raises.

    Raises:
        MeshError: (without ``problems``) a mesh file is missing, unreadable or of a
            type Foxglove does not draw, or a visual's numbers are not what URDF says.
    """
    path = Path(urdf)
    root = ET.parse(path).getroot()
    colours = _colours(root, path)
    out = []
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            try:
                found = _visual(str(link.get("name")), visual, path, colours)
            except MeshError as e:
                if problems is None:
                    raise
                problems.append(str(e))
                continue
            if found is not None:
                out.append(found)
    return out


def without_meshes(urdf_text: str, visuals: list[MeshVisual]) -> str:
    """The URDF without the mesh visuals and collisions of ``visuals`` (each one's link
    and file), the rest as it is."""
    drawn = {(v.link, v.filename) for v in visuals}
    root = ET.fromstring(urdf_text)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                mesh = element.find("geometry/mesh")
                if mesh is not None and (link.get("name"), mesh.get("filename")) in drawn:
                    link.remove(element)
    return ET.tostring(root, encoding="unicode")


def mesh_scene(visuals: list[MeshVisual], stamp: Any) -> Any:
    """A ``foxglove.SceneUpdate`` of the visuals: one entity per link, in the link's
    frame and locked to it, each file's bytes embedded (read once, here).

    An STL file has no colour: it takes the URDF's, or grey. Other files keep their
    own materials unless the URDF gives a colour.

    Raises:
        OSError: a file could not be read.
    """
    import foxglove.messages as fm

    by_link: dict[str, list[Any]] = {}
    for v in visuals:
        stl = v.media_type == "model/stl"
        r, g, b, a = v.rgba if v.rgba is not None else GREY
        by_link.setdefault(v.link, []).append(
            fm.ModelPrimitive(
                pose=fm.Pose(
                    position=fm.Vector3(x=v.xyz[0], y=v.xyz[1], z=v.xyz[2]),
                    orientation=fm.Quaternion(
                        x=v.quaternion[0], y=v.quaternion[1], z=v.quaternion[2], w=v.quaternion[3]
                    ),
                ),
                scale=fm.Vector3(x=v.scale[0], y=v.scale[1], z=v.scale[2]),
                color=fm.Color(r=r, g=g, b=b, a=a),
                override_color=stl or v.rgba is not None,
                url=v.url,
                media_type=v.media_type,
                data=v.path.read_bytes() if v.path is not None else b"",
            )
        )
    entities = [
        fm.SceneEntity(
            timestamp=stamp,
            frame_id=link,
            id=f"mesh/{link}",
            frame_locked=True,
            models=models,
        )
        for link, models in by_link.items()
    ]
    return fm.SceneUpdate(entities=entities)
