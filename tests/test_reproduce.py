"""``stridyn reproduce --json`` (the full run ``make demo`` makes) and ``make errata``, once each.

Every number in the report is checked against an independent computation (yourdfpy's parse of the same
URDF, Pinocchio forward kinematics and centre of mass recomputed here, the paper's transcribed tables,
the HTML's own scene commands), and the generated documents are reproducible byte for byte: the run's
figures and errata equal the tracked ``docs/figures`` and ``docs/errata``, so a diff there means a changed
result (regenerate with ``make demo`` / ``make errata``). The same run serves both, so the suite pays for
one regeneration; that a run does not depend on the process or hash seed is ``test_determinism``'s.
"""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

from stridyn.strider import BodyPose, Strider
from stridyn.strider.model.paper_data import PAPER_FEET, PAPER_POSE, TABLE5, TABLE5_DECIMALS, TABLE6_PRINTED
from stridyn.viz.scenes import wright_description

ROOT = Path(__file__).resolve().parents[1]


def _start(argv, cwd, **kw):
    return subprocess.Popen([sys.executable, "-m", "stridyn", *argv], cwd=cwd, text=True, **kw)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The report, its text and the run's folder: ``make errata``'s two commands and ``make demo``'s
    reproduce, side by side, with the output folders moved into a temporary folder."""
    tmp = tmp_path_factory.mktemp("reproduce")
    errata = [_start(["errata", paper, "--out", str(tmp / "errata")], tmp, stdout=subprocess.DEVNULL,
                     stderr=subprocess.PIPE) for paper in ("wright", "strider")]
    # --json -: the report on stdout, the text on stderr (as a pipeline into jq would use it)
    rep = _start(["reproduce", "--out", str(tmp / "out"), "--figures", str(tmp / "fig"), "--json", "-"], tmp,
                 stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, text = rep.communicate(timeout=600)
    assert rep.returncode == 0, text
    for p in errata:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    return json.loads(out), text, tmp


@pytest.fixture(scope="module")
def strider():
    return Strider()


def _pose(d) -> BodyPose:
    return BodyPose(np.array(d["rotation"]), np.array(d["translation"]))


def test_model_summaries_agree_with_yourdfpy(run, strider):
    report = run[0]
    for name, desc in (("wright", wright_description()), ("strider", strider.description)):
        m = report["models"][name]
        urdf = desc.yourdfpy()
        mass = sum(link.inertial.mass for link in urdf.robot.links if link.inertial is not None)
        assert m["total_mass_kg"] == pytest.approx(mass, rel=1e-12)
        revolute = [j["name"] for j in m["joints"] if j["type"].startswith("JointModelR")]
        assert revolute == list(urdf.actuated_joint_names)
        urdf.update_cfg(np.zeros(len(urdf.actuated_joint_names)))
        for frame, pos in m["feet_at_neutral_m"].items():
            link = frame if frame in urdf.link_map else urdf.joint_map[frame].child
            T = urdf.get_transform(link, urdf.base_link)  # free flyer at identity: base frame = world
            np.testing.assert_allclose(pos, T[:3, 3], atol=1e-12)


def test_table5_against_the_paper_and_pinocchio(run, strider):
    t5 = run[0]["table5"]
    np.testing.assert_array_equal(t5["printed_deg"], TABLE5)
    computed = np.array(t5["computed_deg"])
    independent_match = np.array([[round(v, int(d)) == p for v, d, p in zip(rv, rd, rp)]
                                  for rv, rd, rp in zip(computed, TABLE5_DECIMALS, TABLE5)])
    assert np.array_equal(np.array(t5["match"]), independent_match)
    assert t5["matched"] == independent_match.sum() == 9  # the paper's Table 5 is reproduced
    # the computed angles put Pinocchio's feet on Table 4's footholds
    model, data = strider.model, strider.model.createData()
    q = strider.q_from(PAPER_POSE, np.radians(computed))
    pin.framesForwardKinematics(model, data, q)
    feet = np.array([data.oMf[model.getFrameId(f"leg{i}_foot")].translation for i in (1, 2, 3)])
    np.testing.assert_allclose(feet, PAPER_FEET, atol=1e-9)
    for line, row in zip([ln for ln in run[1].splitlines() if re.match(r"\s+[123]\s+-?\d", ln)][:3], TABLE5):
        assert all(f"{v:.3f}" in line for v in row)  # the printout shows the printed values


def test_table6_solutions_close_the_tripod_and_stability_is_independent(run, strider):
    t6 = run[0]["table6"]
    assert t6["n_real"] == len(t6["solutions"])
    assert t6["n_total"] == 16 and t6["n_real"] == 6  # as the paper reports
    model, data = strider.model, strider.model.createData()
    ccw = np.cross(PAPER_FEET[1] - PAPER_FEET[0], PAPER_FEET[2] - PAPER_FEET[0])[2] > 0
    for sol in t6["solutions"]:
        q = strider.q_from(_pose(sol["pose"]), np.radians(sol["angles_deg"]))
        pin.framesForwardKinematics(model, data, q)
        feet = np.array([data.oMf[model.getFrameId(f"leg{i}_foot")].translation for i in (1, 2, 3)])
        np.testing.assert_allclose(feet, PAPER_FEET, atol=1e-9)
        com = pin.centerOfMass(model, data, q)
        tri = PAPER_FEET[:, :2] if ccw else PAPER_FEET[::-1, :2]

        def inside(p):  # strictly left of every edge of the counter-clockwise triangle
            return all((b - a)[0] * (p[1] - a[1]) - (b - a)[1] * (p[0] - a[0]) > 0
                       for a, b in zip(tri, np.roll(tri, -1, axis=0)))

        body = _pose(sol["pose"]).translation
        # the paper's criteria (§4.2): body above the ground, body and centre of mass over the triangle
        assert sol["stable"] == (body[2] > 0 and inside(body) and inside(com)), sol
        assert bool(sol["reasons"]) == (not sol["stable"]), sol
    # matched / unmatched counts consistent with the rows, and rows are Table 6 as printed
    np.testing.assert_array_equal([r["printed"] for r in t6["rows"]], TABLE6_PRINTED)
    assert t6["values_matched"] == sum(sum(r["match"]) for r in t6["rows"])
    assert t6["stability_matched"] == sum(r["stable"] == r["paper_stable"] for r in t6["rows"])
    stable_rows = sorted(r["number"] for r in t6["rows"] if r["stable"])
    assert stable_rows == sorted(s["paper_row"] for s in t6["solutions"] if s["stable"])


def test_errata_summaries_are_the_records_counted(run):
    for paper, e in run[0]["errata"].items():
        recs, s = e["records"], e["summary"]
        assert s["entries"] == len(recs) > 0
        for status in ("ok", "wrong", "missing"):
            assert s[status] == sum(r["status"] == status for r in recs), (paper, status)
        wrong = [r for r in recs if r["status"] == "wrong" and isinstance(r["max_abs_error"], float)]
        if wrong:
            assert s["worst_error"] == max(r["max_abs_error"] for r in wrong)


def test_summary_counts_are_consistent(run):
    report = run[0]
    items = report["summary"]["items"]
    assert report["summary"]["matched"] == sum(i["matched"] for i in items)
    assert report["summary"]["total"] == sum(i["total"] for i in items)
    for i in items:
        assert 0 <= i["matched"] <= i["total"]
        assert len(i["unmatched"]) == i["total"] - i["matched"], i["item"]
    by_name = {i["item"]: i for i in items}
    assert by_name["Table 5 values"]["matched"] == report["table5"]["matched"]
    errata_ok = {p: e["summary"]["ok"] for p, e in report["errata"].items()}
    assert [i["matched"] for i in items if "errata" in i["item"]] == list(errata_ok.values())
    assert "Summary: what matched the papers and what did not" in run[1]


def test_table6_html_scene_holds_every_solution(run):
    report, _, tmp = run
    html = (tmp / "out" / "table6_solutions.html").read_text()
    assert "new MeshCat.Viewer" in html
    paths = set()
    for blob in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html):
        msg = umsgpack.unpackb(base64.b64decode(blob))
        if msg.get("type") == "set_object":
            paths.add(msg["path"])
    n = report["table6"]["n_real"]
    for k in range(1, n + 1):
        for part in ("robot/visuals/leg1_foot_0", "footholds/0", "support_triangle/fill", "ground"):
            assert f"/meshcat/solutions/{k}/{part}" in paths, (k, part)
    assert f"/meshcat/solutions/{n + 1}/ground" not in paths


def test_figures_written(run):
    from PIL import Image

    report = run[0]
    for key, path in report["figures"].items():
        img = np.asarray(Image.open(path).convert("RGB"))
        assert img.shape[0] > 200 and img.shape[1] > 400, key
        assert (img < 200).mean() > 0.01, f"{key} is blank"  # something is drawn on the white canvas


def test_real_roots_of_the_degree16_polynomial_are_the_verified_solutions(run):
    """The polynomial's real roots (figure table6_degree16_roots.png) are exactly the solutions that
    close the tripod in Pinocchio; the complex ones come in conjugate pairs."""
    t6 = run[0]["table6"]
    roots = np.array([[complex(*z) for z in row] for row in t6["roots_deg"]])
    assert roots.shape == (16, 3)
    real = np.all(np.abs(roots.imag) < 1e-6, axis=1)
    assert real.sum() == t6["n_real"]
    cols = [(0, 0), (1, 1), (2, 2)]  # Θ21, Θ32, Θ43 in the (leg, joint-2) layout
    solved = np.array([[s["angles_deg"][r][c] for r, c in cols] for s in t6["solutions"]])
    for root in roots[real].real:
        d = np.abs((solved - root + 180.0) % 360.0 - 180.0).max(axis=1)
        assert d.min() < 1e-6, root
    complex_roots = roots[~real]
    for z in complex_roots:
        assert np.min(np.abs(complex_roots - z.conjugate()).max(axis=1)) < 1e-6


def test_the_printout_lists_every_file_the_run_wrote_with_its_folder(run):
    report, text, tmp = run
    on_disk = sorted(str(p) for d in (tmp / "out", tmp / "fig") for p in d.rglob("*") if p.is_file())
    assert report["files"] == on_disk and len(on_disk) >= 10  # figures, scenes and the demos' own files
    listed = text.split(f"Files written ({len(on_disk)}):\n")[1].splitlines()
    assert [line.strip() for line in listed[:len(on_disk)]] == on_disk
    assert text.startswith("reproduce: ") and "figures -> " in text.splitlines()[0]


@pytest.mark.parametrize("tracked, generated", [("errata", "errata"), ("figures", "fig")])
def test_regenerated_documents_are_the_tracked_bytes(run, tracked, generated):
    names = sorted(p.name for p in (ROOT / "docs" / tracked).iterdir() if p.is_file())
    made = {p.name for p in (run[2] / generated).iterdir()}
    assert names and set(names) <= made, f"docs/{tracked} files the generator no longer writes: " \
                                         f"{sorted(set(names) - made)}"
    for name in names:
        assert (run[2] / generated / name).read_bytes() == (ROOT / "docs" / tracked / name).read_bytes(), \
            f"docs/{tracked}/{name} differs from what the code generates (run make errata / make demo)"


def test_errata_numbers_are_rounded_for_the_report(run):
    from stridyn.errata import REPORT_DIGITS, ROUNDING_FLOOR

    doc = json.loads((run[2] / "errata" / "wright.json").read_text())
    for rec in doc["records"]:
        x = rec["max_abs_error"]
        if isinstance(x, float) and x != 0.0:
            assert abs(x) >= ROUNDING_FLOOR and float(f"{x:.{REPORT_DIGITS}g}") == x, rec["entry"]
