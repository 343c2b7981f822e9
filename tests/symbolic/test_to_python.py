"""to_python writes a standalone module: in a subprocess where stridyn cannot be imported it loads,
compiles and agrees with the in-process compiled equations."""

import json
import subprocess
import sys

import numpy as np

from .conftest import derivation, states

SCRIPT = r"""
import importlib.util, json, sys
sys.modules["stridyn"] = None  # stridyn is installed in this environment: make it unimportable
try:
    import stridyn  # noqa: F401
except ImportError:
    pass
else:
    raise SystemExit("stridyn is importable")
import numpy as np
spec = importlib.util.spec_from_file_location("leg", sys.argv[1])
leg = importlib.util.module_from_spec(spec)
spec.loader.exec_module(leg)
data = json.loads(sys.argv[2])
q, qd, base = (np.array(data[k]) for k in ("q", "qd", "base"))
gp = np.concatenate([leg.GRAVITY, [p[1] for p in leg.PARAMETERS]])
compiled = leg.evaluate(q, qd, base, gp)
vectorised = leg.allocate(q.shape[0])
leg.evaluate_numpy_into(q, qd, base, gp, *vectorised)
one = leg.evaluate_one(q[0].copy(), qd[0].copy(), base[:1].copy(), gp)
print(json.dumps({"compiled": [a.tolist() for a in compiled], "numpy": [a.tolist() for a in vectorised],
                  "one": [a.tolist() for a in one], "joints": list(leg.JOINTS)}))
"""


def test_the_standalone_module_agrees_without_stridyn(tmp_path):
    der = derivation("solo12", "FL_FOOT", None, "symbolic")
    path = der.to_python(tmp_path / "solo_fl.py")
    q, qd, base = states(der, 3, seed=11)
    expected = der.compile()(q, qd, base, with_B=True)
    arg = json.dumps({"q": q.tolist(), "qd": qd.tolist(), "base": base.packed.tolist()})
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(path), arg], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got["joints"] == list(der.joints)
    for k, name in enumerate(expected._fields):
        ref = getattr(expected, name)
        assert np.allclose(got["compiled"][k], ref, rtol=1e-13, atol=1e-13), name
        assert np.allclose(got["numpy"][k], ref, rtol=1e-12, atol=1e-12), name
        assert np.allclose(got["one"][k], ref[0], rtol=1e-13, atol=1e-13), name
