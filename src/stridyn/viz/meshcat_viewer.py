"""Robots in a meshcat scene, through Pinocchio's ``MeshcatVisualizer``.

A :class:`Scene` is either *served* (a :class:`~stridyn.viz.server.MeshcatServer` on 127.0.0.1,
viewed live in a browser) or *recorded* (an in-process copy of meshcat's scene tree, no server, no
port) — both export the same self-contained HTML (``Scene.save_html``). Robots are added as
:class:`RobotView`\\ s, several instances of one model side by side if wanted; markers (ground,
points, lines, polygons) and meshcat animations of configuration trajectories complete the scene.
All positions are in the scene's world frame [m], z up (meshcat's convention).
"""

from __future__ import annotations

import contextlib
import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from stridyn._validation import as_float_array, as_positive
from stridyn.errors import InputError
from stridyn.viz.server import DEFAULT_HOST, MeshcatServer

#: Vertical field of view of meshcat's default camera [deg] (``THREE.PerspectiveCamera(75, ...)``).
CAMERA_FOV_DEG = 75.0
#: Direction from the content to the camera that :meth:`Scene.fit_camera` uses by default (front
#: left, above: the robots' -y side, as the labels face).
CAMERA_DIRECTION = (0.55, -1.0, 0.55)

#: RGBA colours used across stridyn's scenes.
COLORS = {
    "robot": (0.55, 0.60, 0.70, 1.0),
    "stable": (0.20, 0.70, 0.30, 1.0),
    "unstable": (0.85, 0.25, 0.20, 1.0),
    "ground": (0.85, 0.85, 0.80, 1.0),
    "ground_see_through": (0.85, 0.85, 0.80, 0.3),
    "grid": (0.35, 0.35, 0.35, 1.0),
    "foothold": (0.10, 0.10, 0.10, 1.0),
    "triangle": (0.95, 0.70, 0.10, 0.45),
    "path": (0.10, 0.35, 0.90, 1.0),
}


def _hex(rgba: Sequence[float]) -> int:
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgba[:3])
    return (r << 16) + (g << 8) + b


def _rgba(color, name: str = "color") -> tuple[float, float, float, float]:
    if isinstance(color, str):
        if color not in COLORS:
            raise InputError(f"{name} must be RGBA or one of {', '.join(COLORS)}; got {color!r}", color)
        return COLORS[color]
    arr = as_float_array(color, name, (None,))
    if arr.size not in (3, 4) or np.any(arr < 0) or np.any(arr > 1):
        raise InputError(f"{name} must be 3 or 4 numbers in [0, 1], got {arr.tolist()}", color)
    return tuple(arr.tolist()) + ((1.0,) if arr.size == 3 else ())


def _check_name(name: str) -> str:
    if not isinstance(name, str) or not name.strip("/"):
        raise InputError(f"scene object name must be a non-empty string, got {name!r}", name)
    return name.strip("/")


class _Reply:
    """Stands in for the bridge's ZeroMQ reply socket: keeps the last reply."""

    def __init__(self):
        self.last = b""

    def send(self, data: bytes) -> None:
        self.last = data


class RecordingWindow:
    """A meshcat window without a server: commands update an in-process copy of meshcat's scene
    tree, handled by meshcat's own bridge code, so :meth:`get_scene` returns exactly the static
    HTML a server would."""

    web_url = None

    def __init__(self):
        from meshcat.servers.tree import SceneTree
        from meshcat.servers.zmqserver import ZMQWebSocketBridge

        bridge = ZMQWebSocketBridge.__new__(ZMQWebSocketBridge)  # no sockets, no ports
        bridge.tree = SceneTree()
        bridge.websocket_pool = set()
        bridge.zmq_socket = _Reply()
        self._bridge = bridge

    def send(self, command) -> None:
        import umsgpack

        data = command.lower()
        self._bridge.handle_zmq([data["type"].encode(), data["path"].encode(), umsgpack.packb(data)])
        if self._bridge.zmq_socket.last != b"ok":
            raise RuntimeError(f"meshcat rejected {data['type']} at {data['path']}: {self._bridge.zmq_socket.last!r}")

    def get_scene(self) -> str:
        self._bridge.handle_zmq([b"get_scene"])
        return self._bridge.zmq_socket.last.decode("utf-8")

    def paths(self) -> list[str]:
        """Paths of every node holding an object (e.g. ``/meshcat/ground``)."""
        out = []

        def walk(node, prefix):
            if node.object is not None:
                out.append(prefix or "/")
            for key, child in node.items():
                walk(child, f"{prefix}/{key}")

        walk(self._bridge.tree, "")
        return out


class Scene:
    """A meshcat scene: robots, markers and animations; served live or recorded for HTML export.

    Args:
        serve: start a :class:`MeshcatServer` and send everything to it (view it at :attr:`url`);
            otherwise record the scene in-process (no server) for :meth:`save_html`.
        host: interface the server listens on (``serve=True`` only); default ``127.0.0.1``; beyond
            loopback a :class:`~stridyn.viz.server.NetworkExposureWarning` says who can then see the scene.
        port: server port (``serve=True`` only); default the first free one from 7000.

    Raises:
        InputError: malformed ``host`` / ``port``.
        ServerError: the server could not start.
    """

    def __init__(self, *, serve: bool = False, host: str = DEFAULT_HOST, port: int | None = None):
        import meshcat
        from meshcat.visualizer import ViewerWindow

        self.server: MeshcatServer | None = None
        if serve:
            self.server = MeshcatServer(host, port)
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL itself
                window = ViewerWindow(self.server.zmq_url, start_server=False, server_args=[])
        else:
            window = RecordingWindow()
        self.vis = meshcat.Visualizer(window=window)
        self.robots: dict[str, RobotView] = {}
        self._animation = None
        self._marker_points: dict[str, np.ndarray] = {}  # what fit_camera frames besides the robots [m]
        self.title: str | None = None
        self.caption: str = ""

    # -- scene-wide ------------------------------------------------------------------------------
    @property
    def url(self) -> str | None:
        """URL of the live view (``None`` for a recorded scene)."""
        return self.server.web_url if self.server else None

    def __getitem__(self, name: str):
        return self.vis[_check_name(name)]

    def set_camera(self, position, target=(0.0, 0.0, 0.0)) -> None:
        """Place the camera at ``position`` looking at ``target`` (world frame, [m])."""
        position = as_float_array(position, "position", (3,))
        target = as_float_array(target, "target", (3,))
        offset = position - target
        if np.linalg.norm(offset) < 1e-9:
            raise InputError(f"camera position {position.tolist()} coincides with its target", position)
        # meshcat 0.3.2's orbit controls always look at the origin and cannot be re-targeted from
        # Python, so the content (everything under /meshcat) is shifted by -target instead.
        T = np.eye(4)
        T[:3, 3] = -target
        self.vis.set_transform(T)
        self.vis["/Axes"].set_property("visible", bool(np.allclose(target, 0.0)))
        # the camera node sits in a y-up frame rotated into meshcat's z-up world: (x, z, -y)
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(offset[0]), float(offset[2]), float(-offset[1])])

    def content_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box (lo, hi) [m, world frame] around the robots' visual geometry at their
        displayed configurations and the markers (points, lines, polygons); grounds, grids and labels
        are background and not counted.

        Raises:
            InputError: the scene shows nothing to frame.
        """
        boxes = [view.bounds() for view in self.robots.values()]
        boxes += [(p.min(axis=0), p.max(axis=0)) for p in self._marker_points.values() if len(p)]
        if not boxes:
            raise InputError("the scene has no robot or marker to frame", list(self.robots))
        return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)

    def fit_camera(self, direction=CAMERA_DIRECTION, *, margin: float = 1.1) -> tuple[np.ndarray, np.ndarray]:
        """Aim the camera at the centre of :meth:`content_bounds` from ``direction`` (world frame), at
        the distance where the box's bounding sphere, enlarged by ``margin``, just fills the vertical
        field of view (:data:`CAMERA_FOV_DEG`): a 0.4 m quadruped and a 10 m row of robots both fill
        the page.

        Returns:
            ``(position, target)`` of the camera [m, world frame].

        Raises:
            InputError: nothing to frame, a zero direction or a margin <= 0.
        """
        direction = as_float_array(direction, "direction", (3,))
        margin = as_positive(margin, "margin")
        norm = float(np.linalg.norm(direction))
        if norm < 1e-12:
            raise InputError(f"camera direction must not be zero, got {direction.tolist()}", direction)
        lo, hi = self.content_bounds()
        target = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.05)
        distance = margin * radius / math.sin(math.radians(CAMERA_FOV_DEG) / 2)
        position = target + direction / norm * distance
        self.set_camera(position, target)
        return position, target

    def set_title(self, title: str, caption: str = "") -> None:
        """A title (and a caption under it) written in the page: an overlay at the top left of the
        exported HTML (:meth:`static_html`) and, in a served scene, a label card above the content."""
        if not isinstance(title, str) or not title.strip():
            raise InputError(f"title must be a non-empty string, got {title!r}", title)
        self.title, self.caption = title.strip(), str(caption).strip()
        if self.server is not None and (self.robots or self._marker_points):
            lo, hi = self.content_bounds()
            height = max(0.04, 0.06 * float(np.linalg.norm(hi - lo)))
            self.add_label("title", self.title, [(lo[0] + hi[0]) / 2, lo[1], hi[2] + 1.5 * height], height=height)

    def set_visible(self, name: str, visible: bool) -> None:
        """Show or hide a scene object (a robot's name hides the whole robot)."""
        self.vis[_check_name(name)].set_property("visible", bool(visible))

    def hide_grid(self) -> None:
        """Hide meshcat's default grid (useful when a ground plane is shown)."""
        self.vis["/Grid"].set_property("visible", False)

    def delete(self, name: str) -> None:
        """Remove a scene object and its children."""
        self.vis[_check_name(name)].delete()
        self.robots.pop(_check_name(name), None)
        prefix = _check_name(name)
        for key in [k for k in self._marker_points if k == prefix or k.startswith(prefix + "/")]:
            del self._marker_points[key]

    # -- robots ----------------------------------------------------------------------------------
    def add_robot(self, robot, name: str = "robot", *, color=None, q=None) -> RobotView:
        """Add one instance of a robot.

        Args:
            robot: a :class:`stridyn.descriptions.RobotDescription` (or anything with ``model`` and
                ``visual_model``).
            name: scene path of this instance (several instances need different names).
            color: RGBA in [0, 1] or a :data:`COLORS` key overriding the description's colours;
                ``None`` keeps them.
            q: configuration to show (``None``: Pinocchio's neutral configuration).

        Returns:
            The :class:`RobotView`.

        Raises:
            InputError: ``name`` already used, bad colour or configuration.
        """
        name = _check_name(name)
        if name in self.robots:
            raise InputError(f"a robot named {name!r} is already in the scene", name)
        view = RobotView(self, robot, name, color=None if color is None else _rgba(color))
        self.robots[name] = view
        view.display(pin.neutral(view.model) if q is None else q)
        return view

    # -- markers ---------------------------------------------------------------------------------
    def add_ground(self, size: float = 4.0, *, z: float = 0.0, center=(0.0, 0.0), name: str = "ground",
                   color="ground") -> None:
        """A thin square slab of side ``size`` [m] centred on ``center`` (x, y) [m], whose top face is
        the plane ``z`` [m]."""
        import meshcat.geometry as mg

        size = as_positive(size, "size")
        z = float(as_float_array(z, "z", ()))
        center = as_float_array(center, "center", (2,))
        thickness = 0.01
        self[name].set_object(mg.Box([size, size, thickness]), _material(color))
        T = np.eye(4)
        T[:2, 3] = center
        T[2, 3] = z - thickness / 2
        self[name].set_transform(T)

    def add_grid(self, size: float, spacing: float, *, z: float = 0.0, center=(0.0, 0.0), name: str = "grid",
                 color="grid", label: bool = True) -> None:
        """A square grid of lines ``spacing`` [m] apart on the plane ``z`` [m], ``size`` [m] wide and
        centred on ``center`` (x, y) [m]: the scale of what stands on it. With ``label``, a card
        "grid: <spacing> m" at its front-left corner. Replaces meshcat's default 1 m grid.

        Raises:
            InputError: ``size`` or ``spacing`` <= 0, or more than 400 lines.
        """
        import meshcat.geometry as mg

        size, spacing = as_positive(size, "size"), as_positive(spacing, "spacing")
        z = float(as_float_array(z, "z", ()))
        cx, cy = as_float_array(center, "center", (2,))
        n = int(round(size / spacing))
        if n > 200:
            raise InputError(f"a grid of {size} m every {spacing} m has {n + 1} lines per side (at most 201)",
                             spacing)
        half = n * spacing / 2
        ticks = np.linspace(-half, half, n + 1)
        segs = []
        for t in ticks:
            segs += [(cx + t, cy - half, z), (cx + t, cy + half, z), (cx - half, cy + t, z), (cx + half, cy + t, z)]
        pts = np.array(segs, dtype=np.float32).T
        self[name].set_object(mg.LineSegments(mg.PointsGeometry(pts),
                                              mg.LineBasicMaterial(color=_hex(_rgba(color)), linewidth=1)))
        self.hide_grid()
        if label:
            height = max(spacing * 0.35, 0.02)
            self.add_label(f"{name}_scale", f"grid: {spacing:g} m", [cx - half + 2.5 * height, cy - half, z + height],
                           height=height, color=color)

    def add_points(self, name: str, points, *, radius: float = 0.03, color="foothold") -> None:
        """Spheres of ``radius`` [m] at ``points`` (n, 3) [m], as ``name/0``, ``name/1``, ..."""
        import meshcat.geometry as mg

        pts = as_float_array(points, "points", (None, 3))
        radius = as_positive(radius, "radius")
        material = _material(color)
        self._marker_points[_check_name(name)] = np.concatenate([pts - radius, pts + radius]) if len(pts) else pts
        for i, p in enumerate(pts):
            self[f"{name}/{i}"].set_object(mg.Sphere(radius), material)
            T = np.eye(4)
            T[:3, 3] = p
            self[f"{name}/{i}"].set_transform(T)

    def add_line(self, name: str, points, *, color="path", closed: bool = False) -> None:
        """A polyline through ``points`` (n, 3) [m] (closed into a loop if asked)."""
        import meshcat.geometry as mg

        pts = as_float_array(points, "points", (None, 3))
        if len(pts) < 2:
            raise InputError(f"a line needs at least 2 points, got {len(pts)}", points)
        kind = mg.LineLoop if closed else mg.Line
        self._marker_points[_check_name(name)] = pts
        self[name].set_object(kind(mg.PointsGeometry(pts.T.astype(np.float32)),
                                   mg.LineBasicMaterial(color=_hex(_rgba(color)), linewidth=2)))

    def add_polygon(self, name: str, vertices, *, color="triangle") -> None:
        """A filled convex polygon (fan-triangulated) with its outline; ``vertices`` (n, 3) [m]."""
        import meshcat.geometry as mg

        pts = as_float_array(vertices, "vertices", (None, 3))
        if len(pts) < 3:
            raise InputError(f"a polygon needs at least 3 vertices, got {len(pts)}", vertices)
        faces = np.array([[0, i, i + 1] for i in range(1, len(pts) - 1)], dtype=np.uint32)
        self._marker_points[_check_name(name)] = pts
        rgba = _rgba(color)
        material = mg.MeshLambertMaterial(color=_hex(rgba), opacity=rgba[3], transparent=rgba[3] < 1,
                                          side=2)  # THREE.DoubleSide: visible from below too
        self[f"{name}/fill"].set_object(mg.TriangularMeshGeometry(pts, faces), material)
        self.add_line(f"{name}/outline", pts, color=rgba[:3], closed=True)

    def add_label(self, name: str, text: str, position, *, height: float = 0.2, color="foothold") -> None:
        """A text label: a thin vertical card facing -y (the default camera side) centred on
        ``position`` [m], ``height`` [m] tall (meshcat 0.3.2 has no text object; the text is a texture)."""
        import meshcat.geometry as mg

        pos = as_float_array(position, "position", (3,))
        height = as_positive(height, "height")
        png, aspect = _text_png(str(text), _rgba(color))
        texture = mg.ImageTexture(image=mg.PngImage(png))
        material = mg.MeshBasicMaterial(map=texture, transparent=True, opacity=1.0)
        self[name].set_object(mg.Box([height * aspect, 0.002, height]), material)
        T = np.eye(4)
        T[:3, 3] = pos
        self[name].set_transform(T)

    # -- animation -------------------------------------------------------------------------------
    def animate(self, trajectories: dict[str, np.ndarray], *, fps: float = 30.0, play: bool = True,
                repetitions: int = 1, markers: dict[str, np.ndarray] | None = None) -> int:
        """Animate robots along configuration trajectories (one frame per row).

        Args:
            trajectories: robot name -> configurations (n_frames, nq), all with the same n_frames.
            fps: frames per second of playback.
            markers: scene object name -> its translation per frame (n_frames, 3) [m] (markers that
                follow the robots, e.g. the centre of mass).
            play: start playing at once (the browser's "Animations" panel replays it).
            repetitions: how many times it plays.

        Returns:
            The number of frames.

        Raises:
            InputError: unknown robot, wrong shape, NaN, unequal lengths.
        """
        import meshcat.animation as ma

        fps = as_positive(fps, "fps")
        if not trajectories:
            raise InputError("animate needs at least one trajectory", trajectories)
        arrays = {}
        for name, qs in trajectories.items():
            if name not in self.robots:
                raise InputError(f"no robot named {name!r} in the scene; robots: {', '.join(self.robots)}", name)
            arrays[name] = as_float_array(qs, f"trajectory of {name}", (None, self.robots[name].model.nq))
        moves = {_check_name(name): as_float_array(p, f"marker path of {name}", (None, 3))
                 for name, p in (markers or {}).items()}
        lengths = {len(a) for a in arrays.values()} | {len(p) for p in moves.values()}
        if len(lengths) != 1 or 0 in lengths:
            raise InputError(f"trajectories must have the same non-zero number of frames, got {sorted(lengths)}",
                             lengths)
        n = lengths.pop()
        anim = ma.Animation(default_framerate=int(round(fps)) or 1)
        for i in range(n):
            frame = anim.at_frame(self.vis, i)
            for name, qs in arrays.items():
                self.robots[name].display(qs[i], into=frame)
            for name, p in moves.items():
                frame[name].set_transform(_translation(p[i]))
        for name, qs in arrays.items():  # leave the static scene at the first frame
            self.robots[name].display(qs[0])
        for name, p in moves.items():
            self[name].set_transform(_translation(p[0]))
        self.vis.set_animation(anim, play=play, repetitions=int(repetitions))
        self._animation = anim
        return n

    # -- export ----------------------------------------------------------------------------------
    def static_html(self) -> str:
        """The scene as one self-contained HTML page (meshcat's static export, opens offline), with
        the :meth:`set_title` title and caption as an overlay."""
        page = self.vis.static_html()
        if self.title:
            import html

            overlay = ('<div id="stridyn-title" style="position:absolute;left:12px;top:8px;max-width:60%;'
                       'font:15px sans-serif;color:#fff;text-shadow:0 0 3px #000;pointer-events:none">'
                       f'<div style="font-weight:bold;font-size:18px">{html.escape(self.title)}</div>'
                       + (f'<div>{html.escape(self.caption)}</div>' if self.caption else "") + "</div>")
            page = page.replace("<body>", "<body>\n" + overlay, 1)
        return page

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to ``path``, creating its folder if missing.

        Raises:
            InputError: ``path`` is a folder, or a parent of it is a file.
            PermissionError: ``path`` is not writable.
        """
        path = Path(path)
        if path.is_dir():
            raise InputError(f"HTML output path {str(path)!r} is a folder", str(path))
        for parent in path.parents:
            if parent.exists() and not parent.is_dir():
                raise InputError(f"HTML output path {str(path)!r}: {str(parent)!r} is a file, not a folder", str(path))
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html(), encoding="utf-8")
        return path

    def object_paths(self) -> list[str]:
        """Paths of the scene nodes holding an object (recorded scenes only)."""
        window = self.vis.window
        if not isinstance(window, RecordingWindow):
            raise InputError("object_paths() is only available for a recorded scene (serve=False)", window)
        return window.paths()

    def close(self) -> None:
        """Stop the server, if any."""
        if self.server is not None:
            self.server.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _text_png(text: str, rgba) -> tuple[bytes, float]:
    """``text`` rendered on a transparent background: PNG bytes and width / height."""
    from PIL import Image, ImageDraw, ImageFont

    try:
        font = ImageFont.truetype("DejaVuSans.ttf", 48)
    except OSError:  # no DejaVu on this machine: Pillow's bundled font
        font = ImageFont.load_default(size=48)
    left, top, right, bottom = ImageDraw.Draw(Image.new("RGBA", (1, 1))).textbbox((0, 0), text, font=font)
    w, h = right - left + 16, bottom - top + 16
    img = Image.new("RGBA", (w, h), (255, 255, 255, 190))
    ImageDraw.Draw(img).text((8 - left, 8 - top), text, font=font,
                             fill=tuple(int(255 * c) for c in rgba[:3]) + (255,))
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue(), w / h


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _material(color):
    import meshcat.geometry as mg

    rgba = _rgba(color)
    if rgba[3] < 1:  # no depth write: a body behind (below) a see-through tile is drawn, not culled
        return mg.MeshLambertMaterial(color=_hex(rgba), opacity=rgba[3], transparent=True, depthWrite=False)
    return mg.MeshLambertMaterial(color=_hex(rgba), opacity=rgba[3], transparent=False)


class RobotView:
    """One instance of a robot in a :class:`Scene` (a Pinocchio ``MeshcatVisualizer`` under the
    scene path ``name``). Created by :meth:`Scene.add_robot`."""

    def __init__(self, scene: Scene, robot, name: str, *, color=None):
        from pinocchio.visualize import MeshcatVisualizer

        self.scene = scene
        self.name = name
        self.model = robot.model
        self.data = self.model.createData()
        self.visual_model = robot.visual_model
        self.visual_data = pin.GeometryData(self.visual_model)
        # visuals only: the collision meshes would double the size of an exported page
        viz = MeshcatVisualizer(self.model, None, robot.visual_model, data=self.data)
        with contextlib.redirect_stdout(io.StringIO()):
            viz.initViewer(viewer=scene.vis)
        viz.loadViewerModel(rootNodeName=name, visual_color=None if color is None else list(color))
        self.viz = viz
        self.q = pin.neutral(self.model)

    def check_q(self, q) -> np.ndarray:
        """``q`` as a valid configuration of this model: shape (nq,), finite, unit base quaternion.

        Raises:
            InputError: wrong shape, NaN/inf, or a free-flyer quaternion whose norm is not 1.
        """
        q = as_float_array(q, "q", (self.model.nq,))
        for joint in self.model.joints:
            if joint.shortname() == "JointModelFreeFlyer":
                quat = q[joint.idx_q + 3: joint.idx_q + 7]
                if abs(np.linalg.norm(quat) - 1.0) > 1e-6:
                    raise InputError(f"q[{joint.idx_q + 3}:{joint.idx_q + 7}] must be a unit quaternion "
                                     f"(x, y, z, w), got {quat.tolist()}", q)
        return q

    def display(self, q, *, into=None) -> None:
        """Show configuration ``q`` (nq,) (base position [m], quaternion, joint angles [rad]).

        Args:
            q: configuration.
            into: a meshcat animation frame to write the placements into instead of the scene.

        Raises:
            InputError: see :meth:`check_q`.
        """
        q = self.check_q(q)
        if into is None:
            self.viz.display(q)
            self.q = q.copy()
            return
        live = self.viz.viewer
        self.viz.viewer = into  # MeshcatVisualizer only calls viewer[path].set_transform(...)
        try:
            self.viz.display(q)
        finally:
            self.viz.viewer = live
        pin.forwardKinematics(self.model, self.data, self.q)  # data back to the shown configuration

    def show_frames(self, visible: bool = True, frames: Sequence[str] | None = None,
                    axis_length: float = 0.1) -> list[str]:
        """Toggle RGB axis triads (x red, y green, z blue) on the model's frames.

        Args:
            visible: show (True) or hide (False).
            frames: frame names; ``None`` means every joint frame.
            axis_length: triad length [m].

        Returns:
            The names of the frames shown.

        Raises:
            InputError: an unknown frame name.
        """
        axis_length = as_positive(axis_length, "axis_length")
        if frames is None:
            ids = [i for i, f in enumerate(self.model.frames) if f.type == pin.FrameType.JOINT
                   and f.name != "universe"]
        else:
            ids = []
            for fname in frames:
                if not self.model.existFrame(fname):
                    raise InputError(f"unknown frame {fname!r}; frames: "
                                     f"{', '.join(f.name for f in self.model.frames)}", fname)
                ids.append(self.model.getFrameId(fname))
        self.viz.displayFrames(bool(visible), frame_ids=ids, axis_length=axis_length, axis_width=3)
        if visible:
            pin.forwardKinematics(self.model, self.data, self.q)
            self.viz.updateFrames()
        return [self.model.frames[i].name for i in ids]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box (lo, hi) [m, world frame] around the visual geometry at the displayed
        configuration (each geometry's local box placed by Pinocchio's ``oMg``; a geometry without a
        box counts as its origin; a model without visuals as its joint origins)."""
        pin.forwardKinematics(self.model, self.data, self.q)
        pin.updateGeometryPlacements(self.model, self.data, self.visual_model, self.visual_data)
        corners = [np.array([M.translation for M in self.data.oMi[1:]])] if self.model.njoints > 1 else []
        signs = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], dtype=float)
        for geom, oMg in zip(self.visual_model.geometryObjects, self.visual_data.oMg):
            try:
                geom.geometry.computeLocalAABB()
                lo, hi = np.array(geom.geometry.aabb_local.min_), np.array(geom.geometry.aabb_local.max_)
            except (AttributeError, RuntimeError):
                lo = hi = np.zeros(3)
            local = lo + signs * (hi - lo)
            corners.append(local @ oMg.rotation.T + oMg.translation)
        pts = np.concatenate(corners) if corners else np.zeros((1, 3))
        return pts.min(axis=0), pts.max(axis=0)

    def frame_position(self, frame: str) -> np.ndarray:
        """World position [m] of ``frame`` at the displayed configuration."""
        if not self.model.existFrame(frame):
            raise InputError(f"unknown frame {frame!r}", frame)
        pin.framesForwardKinematics(self.model, self.data, self.q)
        return self.data.oMf[self.model.getFrameId(frame)].translation.copy()


def grid_offsets(n: int, spacing: float, columns: int | None = None) -> np.ndarray:
    """Offsets (n, 3) [m] placing ``n`` instances on a grid in the x-y plane, row by row, centred."""
    if n <= 0:
        return np.zeros((0, 3))
    cols = columns or math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    idx = np.arange(n)
    x = (idx % cols - (cols - 1) / 2) * spacing
    y = -(idx // cols - (rows - 1) / 2) * spacing
    return np.stack([x, y, np.zeros(n)], axis=1)
