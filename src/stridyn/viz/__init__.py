"""Visualisation: meshcat scenes of the robots in the browser (live on 127.0.0.1 or exported as one
self-contained HTML file) and matplotlib figures for the docs.

:mod:`~stridyn.viz.server` runs meshcat's server bound to localhost, :mod:`~stridyn.viz.meshcat_viewer`
puts Pinocchio models in a scene, :mod:`~stridyn.viz.scenes` builds the Wright-leg and STriDER scenes,
:mod:`~stridyn.viz.figures` draws the figures.
"""

from stridyn.viz.meshcat_viewer import COLORS, RecordingWindow, RobotView, Scene
from stridyn.viz.server import DEFAULT_HOST, MeshcatServer, ServerError

__all__ = ["COLORS", "DEFAULT_HOST", "MeshcatServer", "RecordingWindow", "RobotView", "Scene", "ServerError"]
