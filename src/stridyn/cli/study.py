"""``stridyn study NAME ...``: parameter studies swept on Dask (:mod:`stridyn.sweep`).

The studies are a registry, :data:`STUDIES`: study name -> ``"module:function"``. The function is
called with ``stridyn study``'s sub-parsers and must add exactly one parser, named like its entry,
whose ``func(args)`` runs the study (progress on stderr, a table on stdout, files where ``-o`` says)
and returns the exit status; errors from :mod:`stridyn.errors` become exit status 2 with a one-line
message. Give every option a help text stating its default, and a ``--scheduler ADDRESS`` option
passed to :func:`stridyn.sweep.run`. An entry whose module is not importable yet is skipped.
"""

from __future__ import annotations

import importlib

#: Study name -> "module:function" adding its parser (see the module docstring for the contract).
STUDIES = {
    "wright-control": "stridyn.studies.wright:register_control",
    "wright-design": "stridyn.studies.wright:register_design",
    "strider-workspace": "stridyn.studies.strider_workspace:register_study",
    "mujoco-strider": "stridyn.studies.mujoco_strider:register",
    "mujoco-solo": "stridyn.studies.mujoco_solo:register",
    "mujoco-wright": "stridyn.studies.mujoco_wright:register",
}


def register(sub) -> None:
    p = sub.add_parser("study", help="run a parameter study on Dask (control, design, workspace)",
                       description="Parameter studies swept with stridyn.sweep on an embedded loopback Dask "
                                   "cluster (default), in process (--scheduler serial) or on any Dask cluster "
                                   "(--scheduler tcp://host:port).")
    studies = p.add_subparsers(dest="study", metavar="NAME", required=True,
                               help="the study to run: " + ", ".join(STUDIES) + " (required)")
    for target in STUDIES.values():
        module, _, func = target.partition(":")
        getattr(importlib.import_module(module), func)(studies)
