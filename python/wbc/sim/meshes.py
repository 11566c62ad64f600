"""The robot's mesh visuals as Foxglove scene entities, so that a log shows them anywhere.

A URDF's ``<mesh>`` visuals name files (``package://`` URIs, paths beside the URDF)
that Foxglove's URDF layer can load only where those files are, and a web browser
never can. :func:`mesh_visuals` reads the visuals, :func:`mesh_scene` puts each
file's bytes into a ``foxglove.SceneUpdate`` (one frame-locked entity per link,
its models embedded), written once at the start of the log; :func:`without_meshes`
is the URDF that ``/robot_description`` then carries, so that the URDF layer draws
the primitive shapes and does not look for the files. HOAP-3's URDF has no mesh.
"""

from __future__ import annotations

import math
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
    xyz: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    """(x, y, z, w) of the visual's ``rpy``."""
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    path: Path
    media_type: str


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
    ``NAME`` above the URDF (as the plant finds it), ``file://`` and plain paths from
    the URDF's folder."""
    if filename.startswith("package://"):
        name, _, rest = filename[len("package://") :].partition("/")
        try:
            return package_folder(urdf, name) / rest
        except ValueError as e:
            raise MeshError(f"{e} (the mesh {filename})") from None
    filename = filename.removeprefix("file://")
    return urdf.resolve().parent / filename


def mesh_visuals(urdf: str | Path) -> list[MeshVisual]:
    """Every mesh visual of the URDF at ``urdf``, in file order.

    Raises:
        MeshError: a mesh file is missing or of a type Foxglove does not draw, or a
            visual's numbers are not what URDF says.
    """
    path = Path(urdf)
    root = ET.parse(path).getroot()
    colours = {}
    for material in root.findall("material"):
        colour = material.find("color")
        if colour is not None and material.get("name"):
            name = material.get("name")
            colours[name] = _numbers(colour.get("rgba"), GREY, f"{path}: material {name} rgba")
    out = []
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None or not mesh.get("filename"):
                continue
            file = _resolve(str(mesh.get("filename")), path)
            media = MEDIA_TYPES.get(file.suffix.lower())
            if media is None:
                raise MeshError(f"{path}: mesh {file.name}: Foxglove draws {sorted(MEDIA_TYPES)}")
            if not file.is_file():
                raise MeshError(f"{path}: mesh file {file} not found")
            where = f"{path}: link {link.get('name')}: visual"
            origin = visual.find("origin")
            zero = (0.0, 0.0, 0.0)
            xyz = _numbers(None if origin is None else origin.get("xyz"), zero, f"{where} xyz")
            rpy = _numbers(None if origin is None else origin.get("rpy"), zero, f"{where} rpy")
            w, x, y, z = quaternion_of_rpy(rpy)
            material = visual.find("material")
            rgba = GREY
            if material is not None:
                colour = material.find("color")
                if colour is not None:
                    rgba = _numbers(colour.get("rgba"), GREY, f"{where} rgba")
                else:
                    rgba = colours.get(material.get("name"), GREY)
            scale = _numbers(mesh.get("scale"), (1.0, 1.0, 1.0), f"{where} mesh scale")
            out.append(
                MeshVisual(
                    link=str(link.get("name")),
                    xyz=(xyz[0], xyz[1], xyz[2]),
                    quaternion=(x, y, z, w),
                    scale=(scale[0], scale[1], scale[2]),
                    rgba=(rgba[0], rgba[1], rgba[2], rgba[3]),
                    path=file,
                    media_type=media,
                )
            )
    return out


def without_meshes(urdf_text: str) -> str:
    """The URDF with its mesh visuals and collisions left out (the rest as it is)."""
    root = ET.fromstring(urdf_text)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                if element.find("geometry/mesh") is not None:
                    link.remove(element)
    return ET.tostring(root, encoding="unicode")


def mesh_scene(visuals: list[MeshVisual], stamp: Any) -> Any:
    """A ``foxglove.SceneUpdate`` of the visuals: one entity per link, in the link's
    frame and locked to it, each file's bytes embedded (read once, here)."""
    import foxglove.messages as fm

    by_link: dict[str, list[Any]] = {}
    for v in visuals:
        r, g, b, a = v.rgba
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
                override_color=True,
                media_type=v.media_type,
                data=v.path.read_bytes(),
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
