"""``wbc.models``: the robot data installed with the package."""

from __future__ import annotations

from pathlib import Path

import pytest
import wbc
import wbc.models

REPO_MODELS = Path(__file__).resolve().parents[2] / "models"


def test_the_shipped_files_are_the_repository_models() -> None:
    assert wbc.models.names() == [
        "g1.robot.toml",
        "g1.toml",
        "hoap3.robot.toml",
        "hoap3.toml",
        "hoap3.urdf",
    ]
    for name in wbc.models.names():
        shipped = wbc.models.path(name)
        assert shipped.is_absolute() and shipped.parent.name == "models"
        assert shipped.read_bytes() == (REPO_MODELS / name).read_bytes(), name


def test_the_installed_package_holds_them() -> None:
    assert wbc.models.HOAP3_URDF.parent == Path(wbc.__file__).parent / "models"


def test_they_load() -> None:
    model = wbc.Model.from_urdf(wbc.models.HOAP3_URDF)
    cfg = wbc.ControllerConfig.from_toml(str(wbc.models.HOAP3_CONFIG))
    assert model.nq == 26
    wbc.Controller(model, cfg)


@pytest.mark.parametrize("name", ["nao.urdf", "../models/hoap3.urdf", "__init__.py/x"])
def test_unknown_file_lists_the_shipped_ones(name: str) -> None:
    with pytest.raises(
        FileNotFoundError,
        match=r"ships g1.robot.toml, g1.toml, hoap3.robot.toml, hoap3.toml, hoap3.urdf$",
    ):
        wbc.models.path(name)
