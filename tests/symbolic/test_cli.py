"""stridyn generate prints the comparison with Pinocchio and writes the module and LaTeX it names;
stridyn check-eom exits 1 on a wrong entry and 0 on a correct table."""

import importlib.util

import numpy as np
import sympy as sp

from stridyn.cli import main

from .conftest import derivation


def test_generate_writes_a_module_that_agrees(tmp_path, capsys):
    out, tex = tmp_path / "solo_fl.py", tmp_path / "solo_fl.tex"
    assert main(["generate", "solo12", "--tip", "FL_FOOT", "-o", str(out), "--latex", str(tex), "--samples", "4"]) == 0
    text = capsys.readouterr().out
    assert "FL_HAA" in text and "entries: 45" in text
    err = float(text.split("states (body moving and tilted): ")[1].split()[0])
    assert err <= 1e-9
    spec = importlib.util.spec_from_file_location("solo_fl_cli", out)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    q = np.array([[0.1, -0.4, 0.9]])
    H = mod.allocate(1)
    mod.evaluate_numpy_into(q, np.zeros((1, 3)), np.concatenate([np.eye(3).ravel(), np.zeros(9)])[None],
                            np.array(mod.GRAVITY), *H)
    assert np.allclose(H[0][0], np.array(derivation("solo12", "FL_FOOT").H.subs(
        dict(zip(derivation("solo12", "FL_FOOT").q, q[0]))), dtype=float), rtol=1e-12)
    assert tex.read_text().count("\n") == 45


def test_check_eom_exits_1_on_a_wrong_entry_and_0_on_a_right_table(tmp_path, capsys):
    der = derivation("solo12", "FL_FOOT")
    good = tmp_path / "good.txt"
    good.write_text("# solo12 FL, first row of H\n" + "".join(f"H[1,{j + 1}] = {der.H[0, j]}\n" for j in range(3))
                    + "".join(f"H[{i + 1},{j + 1}] = {der.H[i, j]}\n" for i in (1, 2) for j in range(i, 3)))
    assert main(["check-eom", str(good), "--source", "solo12", "--tip", "FL_FOOT", "--samples", "3"]) == 0
    bad = tmp_path / "bad.txt"
    bad.write_text(good.read_text().replace("H[1,1] = ", "c = 0.001\nH[1,1] = c + "))
    assert main(["check-eom", str(bad), "--source", "solo12", "--tip", "FL_FOOT", "--samples", "3"]) == 1
    assert "H[1,1]  wrong" in capsys.readouterr().out


def test_check_eom_holds_a_branch_as_generate_does(tmp_path, capsys):
    """so100's jaw held at 0.4 rad beyond the gripper link: the held chain's own H (Pinocchio on the full
    model, the jaw at 0.4) passes with --hold gripper=0.4 and is wrong with the jaw at its neutral 0."""
    from stridyn.symbolic import derive

    der = derive("so100", "gripper", root="lower_arm", hold={"gripper": 0.4})
    table = tmp_path / "so100.txt"
    table.write_text("".join(f"H[{i + 1},{j + 1}] = {der.H[i, j]}\n" for i in range(der.n) for j in range(i, der.n)))
    args = ["check-eom", str(table), "--source", "so100", "--tip", "gripper", "--root", "lower_arm", "--samples", "3"]
    assert main([*args, "--hold", "gripper=0.4"]) == 0
    assert "3 ok, 0 wrong, 0 missing" in capsys.readouterr().out
    assert main(args) == 1
    assert "0 ok, 3 wrong" in capsys.readouterr().out


def test_generate_latex_in_the_printed_form_defines_each_shorthand_once(tmp_path, capsys):
    tex = tmp_path / "solo_fl.tex"
    assert main(["generate", "solo12", "--tip", "FL_FOOT", "--latex", str(tex), "--shorthand", "--samples", "2"]) == 0
    capsys.readouterr()
    lines = tex.read_text().splitlines()
    p = derivation("solo12", "FL_FOOT").printed()
    assert lines == p.to_latex().splitlines()
    assert p.trig
    for sym in p.trig:
        head = f"{sp.latex(sym)} = "
        assert sum(line.startswith(head) for line in lines) == 1
        assert any(sp.latex(sym) in line for line in lines if line.startswith(("H_", "B_", "G_", "A_", "d_", "u_")))
