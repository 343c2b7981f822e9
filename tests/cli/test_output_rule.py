"""The one output rule of every ``stridyn`` command that writes files (``stridyn.cli._common``).

Folders are created up front; a path ending in ``/`` is a folder (a file output goes inside it under
the command's default name); an existing folder given where a file is expected is refused *before any
work* (the work is replaced by a function that fails the test if it is reached).
"""

from __future__ import annotations

import importlib

import pytest

from stridyn.cli import main
from stridyn.cli._common import output_dir, output_file, output_name
from stridyn.errors import InputError


# --- the helper ---------------------------------------------------------------------------------------
def test_a_missing_folder_of_a_file_is_created_up_front(tmp_path):
    path = output_file(tmp_path / "a" / "b" / "x.py", "-o")
    assert path == tmp_path / "a" / "b" / "x.py"
    assert path.parent.is_dir() and not path.exists()


def test_a_trailing_slash_means_a_folder_and_the_default_name_goes_inside(tmp_path):
    path = output_file(f"{tmp_path}/new/", "-o", default_name="wright.urdf")
    assert path == tmp_path / "new" / "wright.urdf"
    assert (tmp_path / "new").is_dir()


def test_a_trailing_slash_without_a_default_name_is_refused(tmp_path):
    with pytest.raises(InputError, match="names a folder"):
        output_file(f"{tmp_path}/new/", "-o")


def test_an_existing_folder_given_as_a_file_is_refused_with_the_fix(tmp_path):
    with pytest.raises(InputError, match="is a folder that exists") as err:
        output_file(tmp_path, "--json", default_name="results.json")
    assert str(tmp_path) in str(err.value) and f"{tmp_path}/" in str(err.value)


def test_a_file_in_the_way_of_a_folder_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    for call in (lambda: output_file(tmp_path / "f" / "x.png", "--figure"), lambda: output_dir(tmp_path / "f", "--out"),
                 lambda: output_dir(tmp_path / "f" / "sub", "--out")):
        with pytest.raises(InputError, match="is a file"):
            call()


def test_standard_output_only_where_allowed(tmp_path):
    assert output_file("-", "-o", stdout_ok=True) is None
    with pytest.raises(InputError, match="standard output"):
        output_file("-", "--html")


def test_default_names_drop_folders_and_description_suffixes():
    assert output_name("solo12", ".py", "FL_FOOT") == "solo12_FL_FOOT.py"
    assert output_name("legs/my_leg.urdf.xacro", ".urdf") == "my_leg.urdf"


# --- every command ------------------------------------------------------------------------------------
def _refuse_work(monkeypatch, target: str) -> None:
    module, _, attr = target.rpartition(".")

    def work(*_a, **_k):
        raise AssertionError(f"{target} ran although the output path is refused")
    monkeypatch.setattr(importlib.import_module(module), attr, work)


#: command (its output option pointing at an existing folder) -> the work it must not start
FILE_OUTPUTS = {
    "urdf": (["urdf", "wright", "-o", "{dir}"], "stridyn.descriptions.load"),
    "view": (["view", "wright", "--html", "{dir}"], "stridyn.viz.meshcat_viewer.Scene"),
    "bench --json": (["bench", "--only", "wright.eom", "--json", "{dir}"], "stridyn.bench.runner.run"),
    "bench --plot": (["bench", "--only", "wright.eom", "--plot", "{dir}"], "stridyn.bench.runner.run"),
    "reproduce --json": (["reproduce", "--json", "{dir}"], "stridyn.reproduce.reproduce"),
    "generate -o": (["generate", "wright", "--tip", "foot", "-o", "{dir}"], "stridyn.symbolic.derive"),
    "generate --latex": (["generate", "wright", "--tip", "foot", "--latex", "{dir}"], "stridyn.symbolic.derive"),
    "check-eom --json": (["check-eom", "{table}", "--source", "wright", "--tip", "foot", "--json", "{dir}"],
                         "stridyn.symbolic.table_check.read_table"),
    "stance --html": (["stance", "solo12", "--foot", "FL_FOOT", "--pose", "0,0,0.25,0,0,0", "--html", "{dir}"],
                      "stridyn.Stance"),
    "study wright-control -o": (["study", "wright-control", "-o", "{dir}"], "stridyn.sweep.run"),
    "study wright-design --figure": (["study", "wright-design", "--figure", "{dir}"], "stridyn.sweep.run"),
}


@pytest.mark.parametrize("name", sorted(FILE_OUTPUTS))
def test_an_existing_folder_as_a_file_output_is_refused_before_any_work(name, tmp_path, monkeypatch, capsys):
    argv, work = FILE_OUTPUTS[name]
    folder = tmp_path / "exists"
    folder.mkdir()
    table = tmp_path / "table.txt"
    table.write_text("H[1,1] = 1\n")
    _refuse_work(monkeypatch, work)
    monkeypatch.chdir(tmp_path)
    status = main([a.format(dir=folder, table=table) for a in argv])
    err = capsys.readouterr().err
    assert status == 2, err
    assert "is a folder that exists" in err and str(folder) in err
    assert list(folder.iterdir()) == []


@pytest.mark.parametrize("argv", [["errata", "wright", "--out", "{file}"],
                                  ["reproduce", "--figures", "{file}/figures"],
                                  ["study", "strider-workspace", "-o", "{file}"]],
                         ids=lambda a: " ".join(a[:2]))
def test_a_folder_output_under_a_file_is_refused(argv, tmp_path, capsys):
    blocker = tmp_path / "blocker"
    blocker.write_text("x")
    status = main([a.format(file=blocker) for a in argv])
    err = capsys.readouterr().err
    assert status == 2 and "is a file, not a folder" in err, err
    assert blocker.read_text() == "x"


def test_urdf_into_a_folder_with_a_trailing_slash(tmp_path, capsys):
    from stridyn.descriptions import load

    assert main(["urdf", "wright", "-o", f"{tmp_path}/outdir/"]) == 0
    written = tmp_path / "outdir" / "wright.urdf"
    assert written.read_text() == load("wright").urdf


def test_generate_creates_the_folders_it_writes_into(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["generate", "wright", "--tip", "foot", "--samples", "1", "-o", "gen/x.py", "--latex", "tex/"]) == 0
    module = (tmp_path / "gen" / "x.py").read_text()
    compile(module, "x.py", "exec")  # a Python module (its numbers are checked in tests/symbolic)
    latex = (tmp_path / "tex" / "wright_foot.tex").read_text()
    assert "H_{1,1}" in latex
    out = capsys.readouterr().out
    assert "wrote gen/x.py" in out and "wrote tex/wright_foot.tex" in out
