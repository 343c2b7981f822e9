"""Robot descriptions: bundled Xacro robots and example-robot-data robots loaded into Pinocchio.

A description is expanded from Xacro with the xacro Python API (no ROS: includes are by relative
path; a .xacro is a program, so a file of the user's is expanded in a child process under a time and a
memory limit, :mod:`stridyn.xacro_sandbox`), checked (:mod:`stridyn.description_checks`: broken trees
and physics refused with their reason), then built into a Pinocchio ``Model`` whose root is a ``JointModelFreeFlyer`` (the floating
base: ``q[:7]`` = position [m] of the base frame in the world frame and its unit quaternion
``(x, y, z, w)``; ``v[:6]`` = linear and angular velocity of the base in the base frame), plus its
visual and collision ``GeometryModel``\\ s and, on demand, the yourdfpy model of the same text.

The geometry is built on first access of ``visual_model`` / ``collision_model``, not at load: reading
the meshes is nearly all of a load's cost (go1's visual meshes take seconds, its kinematic model
milliseconds), and dynamics, equation generation and stances never look at them. ``meshes=False``
loads no geometry at all (empty geometry models), for a description whose mesh files are absent.
"""

from __future__ import annotations

import functools
import io
import math
import xml.dom.minidom
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pinocchio as pin

from stridyn import description_checks, xacro_sandbox
from stridyn.errors import DescriptionError, UnknownRobotError, XacroArgumentError

#: Bundled robots: short name -> Xacro file name under ``robots/urdf/``.
BUNDLED = {"wright": "wright_leg.urdf.xacro", "strider": "strider.urdf.xacro"}

#: Xacro arguments of the bundled robots that are lengths, masses or moments: they must be > 0, or
#: >= 0 where the paper itself uses 0 (STriDER's hip link L1). A negative one would still expand to a
#: URDF (a mirrored link, a negative mass) that Pinocchio accepts without complaint.
POSITIVE_ARGS = {
    "wright_leg.urdf.xacro": {"L1", "L2", "L3", "L4", "m1", "m2", "m3", "m4", "body_mass", "body_length",
                              "body_width", "body_height"} | {f"I{i}_{a}" for i in range(1, 5) for a in ("11", "22", "33")},
    "strider.urdf.xacro": {"L0", "L2", "L3", "L4", "m_body", "m_pelvis", "m_thigh", "m_shank", "body_radius",
                           "body_height", "link_radius"},
}
NONNEGATIVE_ARGS = {"wright_leg.urdf.xacro": {"k"}, "strider.urdf.xacro": {"L1"}}

#: example-robot-data robots whose short name is not derivable from the file layout (several URDFs in one
#: folder, or a name the community uses): name -> (description folder, URDF path inside it). Every other
#: URDF the package ships is found by :func:`example_robots` under its file stem.
EXAMPLE_ALIASES = {
    "solo12": ("solo_description", "robots/solo12.urdf"),
    "solo": ("solo_description", "robots/solo.urdf"),
    "anymal": ("anymal_b_simple_description", "robots/anymal.urdf"),
    "anymal_c": ("anymal_c_simple_description", "urdf/anymal.urdf"),
    "anymal_kinova": ("anymal_b_simple_description", "robots/anymal-kinova.urdf"),
    "go1": ("go1_description", "urdf/go1.urdf"),
    "go2": ("go2_description", "urdf/go2.urdf"),
    "a1": ("a1_description", "urdf/a1.urdf"),
    "hyq": ("hyq_description", "robots/hyq_no_sensors.urdf"),
    "talos": ("talos_data", "robots/talos_reduced.urdf"),
    "talos_full": ("talos_data", "robots/talos_full_v2.urdf"),
    "ur3": ("ur_description", "urdf/ur3_robot.urdf"),
    "ur5": ("ur_description", "urdf/ur5_robot.urdf"),
    "ur10": ("ur_description", "urdf/ur10_robot.urdf"),
    "g1": ("g1_description", "urdf/g1_29dof_rev_1_0.urdf"),
    "tiago": ("tiago_description", "robots/tiago.urdf"),
    "icub": ("icub_description", "robots/icub_reduced.urdf"),
    "romeo": ("romeo_description", "urdf/romeo.urdf"),
    "double_pendulum": ("double_pendulum_description", "urdf/double_pendulum.urdf"),
}


def urdf_dir() -> Path:
    """Folder holding the bundled ``*.urdf.xacro`` files (``robots/urdf/`` of the source tree,
    or the copy installed inside the package)."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "robots" / "urdf", here.parents[1] / "robots" / "urdf"):
        if candidate.is_dir():
            return candidate
    raise DescriptionError(f"bundled robot descriptions not found next to {here}", here)


def bundled_robots() -> tuple[str, ...]:
    """Names accepted by :func:`load` and :func:`expand_xacro` (besides a file path)."""
    return tuple(BUNDLED)


def _resolve(name_or_path: str | Path) -> Path:
    if isinstance(name_or_path, str) and name_or_path in BUNDLED:
        return urdf_dir() / BUNDLED[name_or_path]
    path = Path(name_or_path)
    if isinstance(name_or_path, str) and path.suffix == "" and not path.exists():
        raise UnknownRobotError(
            f"unknown robot {name_or_path!r}: bundled robots are {', '.join(BUNDLED)}; "
            f"example-robot-data robots include {', '.join(EXAMPLE_ALIASES)} "
            f"(all {len(_example_catalogue())}: stridyn.descriptions.example_robots())", name_or_path)
    if not path.is_file():
        raise DescriptionError(f"robot description file not found: {str(path)!r}", str(path))
    return path


def xacro_arguments(name_or_path: str | Path) -> dict[str, str | None]:
    """Declared ``<xacro:arg>`` names of a description with their default values (as text).

    Args:
        name_or_path: bundled robot name (``"wright"``, ``"strider"``) or a path to a Xacro file.

    Returns:
        Mapping argument name -> default text (``None`` when the argument has no default).
    """
    path = _resolve(name_or_path)
    return dict(_declared_args(str(path)))


@functools.lru_cache(maxsize=32)
def _declared_args(path: str) -> tuple[tuple[str, str | None], ...]:
    try:
        dom = xml.dom.minidom.parse(path)
    except Exception as exc:  # noqa: BLE001 - any parse failure is a description error
        raise DescriptionError(f"cannot parse {path!r}: {exc}", path) from exc
    out = []
    for el in dom.getElementsByTagName("xacro:arg"):
        out.append((el.getAttribute("name"), el.getAttribute("default") if el.hasAttribute("default") else None))
    return tuple(out)


def _format_override(name: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise XacroArgumentError(f"xacro argument {name}={value!r} must be finite", value)
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return value
    raise XacroArgumentError(f"xacro argument {name}={value!r} must be a number, bool or string", value)


def _check_overrides(path: Path, overrides: Mapping[str, Any]) -> dict[str, str]:
    declared = dict(_declared_args(str(path)))
    mappings = {}
    for key, value in overrides.items():
        if key not in declared:
            raise XacroArgumentError(
                f"unknown xacro argument {key!r} for {path.name}; declared: {', '.join(sorted(declared))}", key)
        text = _format_override(key, value)
        default = declared[key]
        if default is not None and _is_number(default):
            if not _is_number(text):
                raise XacroArgumentError(f"xacro argument {key}={text!r} must be a number (default {default})", value)
            if not math.isfinite(float(text)):
                raise XacroArgumentError(f"xacro argument {key}={text!r} must be finite", value)
            if key in POSITIVE_ARGS.get(path.name, ()) and float(text) <= 0:
                raise XacroArgumentError(f"xacro argument {key}={text} must be > 0 (a length, mass or moment)", value)
            if key in NONNEGATIVE_ARGS.get(path.name, ()) and float(text) < 0:
                raise XacroArgumentError(f"xacro argument {key}={text} must be >= 0", value)
        mappings[key] = text
    return mappings


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def expand_xacro(name_or_path: str | Path, overrides: Mapping[str, Any] | None = None, *,
                 timeout: float | None = None, memory_mib: float | None = None) -> str:
    """Expand a Xacro description to URDF text.

    A .xacro file is a program (Python expressions, file and environment access): a file of yours is
    expanded in a child process under a time and a memory limit (:mod:`stridyn.xacro_sandbox`); the
    bundled robots, the project's own files, in this process (a child costs a Python start).

    Args:
        name_or_path: bundled robot name or path to a ``.xacro`` file.
        overrides: ``<xacro:arg>`` values, e.g. ``{"L3": 0.6}`` (lengths in [m], masses in [kg],
            angles in [rad], as each description documents).
        timeout: wall-clock limit [s] of a file's expansion (default: ``STRIDYN_XACRO_TIMEOUT``, or 30).
        memory_mib: memory limit [MiB] of a file's expansion (default: ``STRIDYN_XACRO_MEMORY_MIB``, or 1024).

    Returns:
        The expanded URDF as a string.

    Raises:
        UnknownRobotError: ``name_or_path`` is neither a bundled name nor an existing file.
        DescriptionError: the file is missing, or its expansion hit the time or memory limit.
        XacroArgumentError: an override is not declared by the file, is not a valid value, or xacro
            fails on the file.
    """
    path = _resolve(name_or_path)
    mappings = _check_overrides(path, dict(overrides or {}))
    if path.resolve() not in {(urdf_dir() / f).resolve() for f in BUNDLED.values()}:
        return xacro_sandbox.expand(path, mappings, timeout=timeout, memory_mib=memory_mib)
    try:
        return xacro_sandbox.expand_here(path, mappings)
    except Exception as exc:  # xacro raises its own XacroException, NameError, ...
        raise XacroArgumentError(f"xacro failed on {path.name} with overrides {mappings}: {exc}", mappings) from exc


class RobotDescription:
    """A robot loaded into Pinocchio.

    Attributes:
        name: robot name.
        urdf: the URDF text the models were built from.
        model: Pinocchio kinematic/inertial model (free-flyer root unless loaded fixed).
        visual_model: visual geometry, built from :attr:`urdf` on first access (reading the meshes);
            empty when loaded with ``meshes=False``.
        collision_model: collision geometry, likewise.
        package_dirs: folders used to resolve ``package://`` mesh paths.
        overrides: the xacro arguments that were set (bundled robots only).
        meshes: whether geometry is built (``False``: the geometry models are empty).
    """

    def __init__(self, name: str, urdf: str, model: pin.Model, visual_model: pin.GeometryModel | None = None,
                 collision_model: pin.GeometryModel | None = None, package_dirs: list[str] | None = None,
                 overrides: dict[str, Any] | None = None, *, meshes: bool = True):
        self.name, self.urdf, self.model = name, urdf, model
        self.package_dirs = list(package_dirs or [])
        self.overrides = dict(overrides or {})
        self.meshes = bool(meshes)
        # None = not built yet; a geometry handed in (or built once) is kept
        self._geometry = {pin.GeometryType.VISUAL: visual_model, pin.GeometryType.COLLISION: collision_model}

    def _geometry_model(self, kind: pin.GeometryType) -> pin.GeometryModel:
        if self._geometry[kind] is None:
            self._geometry[kind] = (build_geometry(self.model, self.urdf, kind, self.package_dirs, self.name)
                                    if self.meshes else pin.GeometryModel())
        return self._geometry[kind]

    @property
    def visual_model(self) -> pin.GeometryModel:
        """Visual geometry (built on first access).

        Raises:
            DescriptionError: Pinocchio cannot build it (e.g. a mesh file is missing).
        """
        return self._geometry_model(pin.GeometryType.VISUAL)

    @property
    def collision_model(self) -> pin.GeometryModel:
        """Collision geometry (built on first access).

        Raises:
            DescriptionError: Pinocchio cannot build it (e.g. a mesh file is missing).
        """
        return self._geometry_model(pin.GeometryType.COLLISION)

    def yourdfpy(self):
        """The same URDF as a :class:`yourdfpy.URDF` (meshes not loaded), for validation and FK."""
        import yourdfpy

        return yourdfpy.URDF.load(io.BytesIO(self.urdf.encode()), load_meshes=False, build_collision_scene_graph=False,
                                  load_collision_meshes=False)

    def data(self) -> pin.Data:
        """A fresh ``pin.Data`` for :attr:`model`."""
        return self.model.createData()

    def __repr__(self) -> str:
        return f"RobotDescription({self.name!r}, nq={self.model.nq}, nv={self.model.nv}, meshes={self.meshes})"


def build_model(urdf: str, *, free_flyer: bool = True, name: str = "robot") -> pin.Model:
    """Build the Pinocchio kinematic/inertial model (no geometry) from URDF text, after
    :func:`stridyn.description_checks.check_urdf` (broken trees and physics refused with their reason).

    Raises:
        DescriptionError: the URDF fails a check, or Pinocchio cannot parse it (with urdfdom's reason).
    """
    description_checks.check_urdf(urdf, name)
    try:
        with description_checks.cpp_stderr() as said:  # urdfdom prints its reason there
            if free_flyer:
                model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer(), "root_joint")
            else:
                model = pin.buildModelFromXML(urdf)
    except Exception as exc:  # noqa: BLE001 - Pinocchio raises plain RuntimeError/ValueError
        reason = f" (urdfdom: {said[0]})" if said and said[0] else ""
        raise DescriptionError(f"Pinocchio cannot build {name!r} from its URDF: {exc}{reason}", name) from exc
    description_checks.check_body_inertias(model, name)
    return model


def build_geometry(model: pin.Model, urdf: str, kind: pin.GeometryType, package_dirs: list[str] | None = None,
                   name: str = "robot") -> pin.GeometryModel:
    """Build the visual or collision geometry (``kind``) of ``model`` from the same URDF text, reading
    the meshes it names (``package://`` paths resolved against ``package_dirs``).

    Raises:
        DescriptionError: Pinocchio cannot build it (e.g. a mesh file is missing).
    """
    try:
        return pin.buildGeomFromUrdfString(model, urdf, kind, package_dirs=list(package_dirs or []))
    except Exception as exc:  # noqa: BLE001 - Pinocchio raises plain RuntimeError/ValueError
        raise DescriptionError(f"Pinocchio cannot build the {str(kind).split('.')[-1].lower()} geometry of "
                               f"{name!r}: {exc}", name) from exc


def build_models(urdf: str, *, free_flyer: bool = True, package_dirs: list[str] | None = None,
                 name: str = "robot") -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
    """Build Pinocchio model, visual and collision geometry from URDF text (all at once; :func:`load`
    builds the geometry only when it is first used).

    Raises:
        DescriptionError: the URDF fails a check, or Pinocchio cannot parse it.
    """
    model = build_model(urdf, free_flyer=free_flyer, name=name)
    return (model, build_geometry(model, urdf, pin.GeometryType.VISUAL, package_dirs, name),
            build_geometry(model, urdf, pin.GeometryType.COLLISION, package_dirs, name))


def load(source: str | Path | RobotDescription, overrides: Mapping[str, Any] | None = None, *,
         free_flyer: bool = True, meshes: bool = True) -> RobotDescription:
    """Load a robot description into Pinocchio: a bundled Xacro robot, any robot example-robot-data
    ships, or a Xacro/URDF file.

    Args:
        source: ``"wright"``, ``"strider"``, an example-robot-data name (``"solo12"``, ``"talos"``,
            ``"ur5"``, any of :func:`example_robots`), a path to a ``.xacro`` / ``.urdf`` file, or an
            already loaded :class:`RobotDescription` (returned as it is).
        overrides: xacro argument values (see :func:`expand_xacro`); Xacro sources only.
        free_flyer: root the model on a ``JointModelFreeFlyer`` (default) instead of fixing it.
        meshes: build the visual and collision geometry when first used (default), or never
            (``False``: empty geometry models; the kinematic and inertial model is the same).

    Returns:
        The :class:`RobotDescription`.

    Raises:
        UnknownRobotError: a name that is neither bundled, nor shipped by example-robot-data, nor a file.
        DescriptionError, XacroArgumentError: as :func:`expand_xacro`.
    """
    if isinstance(source, RobotDescription):
        if overrides:
            raise XacroArgumentError(f"overrides {dict(overrides)} given with an already loaded robot "
                                     f"{source.name!r}", overrides)
        return source
    if isinstance(source, str) and source not in BUNDLED and source in _example_catalogue():
        if overrides:
            raise XacroArgumentError(f"overrides {dict(overrides)} given for the example-robot-data URDF "
                                     f"{source!r}", overrides)
        return load_example_robot(source, free_flyer=free_flyer, meshes=meshes)
    if not isinstance(source, (str, Path)):
        raise DescriptionError(f"a robot source is a name, a path or a RobotDescription, got "
                               f"{type(source).__name__}", source)
    path = _resolve(source)
    if path.suffix == ".xacro":
        urdf = expand_xacro(path, overrides)
    else:
        if overrides:
            raise XacroArgumentError(f"overrides {dict(overrides)} given for a plain URDF {path.name}", overrides)
        urdf = path.read_text()
    name = source if isinstance(source, str) and source in BUNDLED else path.name.split(".")[0]
    model = build_model(urdf, free_flyer=free_flyer, name=name)
    return RobotDescription(name, urdf, model, None, None, [str(path.parent)], dict(overrides or {}), meshes=meshes)


def robot_names() -> tuple[str, ...]:
    """Every name :func:`load` accepts besides a path: the bundled robots, then example-robot-data's."""
    return (*BUNDLED, *example_robots())


def example_robot_data_share() -> Path:
    """The ``share`` folder of the installed example-robot-data (parent of ``example-robot-data/``)."""
    import site
    import sysconfig

    roots = [sysconfig.get_paths()["purelib"], *site.getsitepackages()]
    candidates = [Path(root) / "cmeel.prefix" / "share" for root in roots]
    for share in candidates:
        if (share / "example-robot-data" / "robots").is_dir():
            return share
    raise DescriptionError("example-robot-data is not installed (pip install example-robot-data)", candidates)


@functools.lru_cache(maxsize=1)
def _example_catalogue() -> dict[str, Path]:
    """Name -> URDF file of every robot the installed example-robot-data ships: the curated
    :data:`EXAMPLE_ALIASES`, then each URDF under its file stem (``ur5_gripper``, ``talos_full_v2``), and
    the description folder's own name (``panda`` for ``panda_description``) where that folder holds one
    URDF or one named like it. A file whose stem names another file is ``folder/stem``
    (``ur/ur3``, ``anymal_c_simple/anymal``)."""
    try:
        robots = example_robot_data_share() / "example-robot-data" / "robots"
    except DescriptionError:
        return {}
    out = {name: robots / folder / rel for name, (folder, rel) in EXAMPLE_ALIASES.items()}
    files = sorted(robots.glob("*/*/*.urdf"))
    stems: dict[str, list[Path]] = {}
    for f in files:
        stems.setdefault(f.stem, []).append(f)
    for stem, paths in stems.items():
        if len(paths) == 1:
            out.setdefault(stem, paths[0])
    for f in files:  # a file whose stem is taken (by an alias or a twin): folder-qualified, "ur/ur3"
        if out.get(f.stem) != f:
            folder = f.parents[1].name.removesuffix("_description").removesuffix("_data")
            out.setdefault(f"{folder}/{f.stem}", f)
    for folder in sorted(p for p in robots.iterdir() if p.is_dir()):
        short = folder.name.removesuffix("_description").removesuffix("_data")
        inside = [f for f in files if f.parents[1] == folder]
        named = [f for f in inside if f.stem == short]
        pick = named[0] if named else (inside[0] if len(inside) == 1 else None)
        if pick is not None:
            out.setdefault(short, pick)
    return out


def example_robots() -> tuple[str, ...]:
    """Names of every robot the installed example-robot-data ships (see :func:`load_example_robot`)."""
    return tuple(_example_catalogue())


def load_example_robot(name: str, *, free_flyer: bool = True, meshes: bool = True) -> RobotDescription:
    """Load a robot shipped by the ``example-robot-data`` package, without ROS.

    Args:
        name: any of :func:`example_robots`: a curated short name (``"solo12"``, ``"anymal"``,
            ``"talos"``, ``"ur5"``, see :data:`EXAMPLE_ALIASES`), a URDF file stem
            (``"talos_full_v2"``), a description folder's name (``"panda"``), or ``folder/stem``
            where a stem alone would be ambiguous (``"ur/ur3"``).
        free_flyer: root the model on a free-flyer joint (default).
        meshes: build the geometry when first used (default) or never (see :func:`load`).

    Raises:
        UnknownRobotError: ``name`` is not shipped by the installed example-robot-data.
        DescriptionError: the package or the file is missing, or Pinocchio cannot parse it.
    """
    catalogue = _example_catalogue()
    if name not in catalogue:
        share = example_robot_data_share()  # raises when the package is missing
        raise UnknownRobotError(f"unknown example-robot-data robot {name!r}; known: {', '.join(catalogue)} "
                                f"(in {share})", name)
    share = example_robot_data_share()
    path = catalogue[name]
    if not path.is_file():
        raise DescriptionError(f"example-robot-data has no file {str(path)!r} for robot {name!r}", str(path))
    urdf = path.read_text()
    # package://<folder>/... resolves against share/example-robot-data/robots
    dirs = [str(share / "example-robot-data" / "robots"), str(share)]
    return RobotDescription(name, urdf, build_model(urdf, free_flyer=free_flyer, name=name), None, None, dirs,
                            meshes=meshes)
