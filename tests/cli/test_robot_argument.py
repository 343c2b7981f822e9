"""Every command that takes a robot takes a bundled name, an example-robot-data name or a file."""

from __future__ import annotations

import pinocchio as pin
import pytest

import stridyn
from stridyn.cli import main


def _model(urdf_text: str) -> pin.Model:
    return pin.buildModelFromXML(urdf_text)


@pytest.mark.parametrize("source", ["wright", "solo12", "ur5"])
def test_urdf_of_a_name_is_the_loaded_robot(source, capsys):
    assert main(["urdf", source]) == 0
    model = _model(capsys.readouterr().out)
    ref = stridyn.load(source, free_flyer=False).model
    assert list(model.names) == list(ref.names) and model.nq == ref.nq


def test_urdf_of_a_file_and_into_a_new_folder(tmp_path, capsys):
    src = tmp_path / "x.urdf"
    src.write_text(stridyn.load("strider").urdf)
    out = tmp_path / "new" / "deeper" / "copy.urdf"
    assert main(["urdf", str(src), "-o", str(out)]) == 0  # the missing folders are created
    assert list(_model(out.read_text()).names) == list(_model(src.read_text()).names)


def test_unknown_robot_is_one_line_naming_it(capsys):
    assert main(["urdf", "tripod9000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "tripod9000" in err[0] and "example_robots()" in err[0]
