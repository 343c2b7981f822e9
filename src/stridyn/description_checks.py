"""Checks of a URDF's text before Pinocchio sees it: broken physics and broken trees, each with its reason.

urdfdom, the parser under ``pin.buildModelFromXML``, is lenient where a wrong number matters:
``mass="nan"`` or ``mass="1.0;2"`` drops the inertial (the body becomes massless) with only a line on
the C++ standard error, a zero ``<axis>`` gives a joint Pinocchio cannot make rigid, an origin of
1e300 m overflows later, a 6000-joint chain crashes the process, and every refusal is one generic
"not a valid URDF". :func:`check_urdf` reads the XML itself (``xml.etree``; expat >= 2.4 refuses
entity-expansion bombs) and raises :class:`~stridyn.errors.DescriptionError` naming the link or joint
and the value; :func:`cpp_stderr` captures what the C++ parser prints so its reason reaches the
exception instead of being lost on the terminal.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator

import numpy as np

from stridyn.errors import DescriptionError

#: Most joints a description may have (Pinocchio 4's URDF parser crashed the process at 6000 in a chain).
MAX_JOINTS = 1000
#: Most joints from the root to any link.
MAX_DEPTH = 1000
#: Largest coordinate [m] of any ``<origin xyz>`` in its parent frame.
MAX_OFFSET = 1e6
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def check_urdf(text: str, name: str = "robot") -> None:
    """Refuse a URDF whose tree or physics is broken, before Pinocchio parses it.

    Checked: the text is a well-formed ``<robot>`` document; links and joints have unique names; every
    joint has a known type and parent/child links that exist; one root, no closed loop, no link with two
    parents, at most :data:`MAX_JOINTS` joints and :data:`MAX_DEPTH` from the root; every ``<inertial>``
    has a finite mass >= 0 [kg] and six finite inertia numbers [kg m^2] (whether the inertia is physical
    is checked on the bodies Pinocchio builds, where links fixed together are summed:
    :func:`check_body_inertias`; 24 of the 86 robots example-robot-data ships have a placeholder
    inertia on some sensor link that only the sum makes physical); every ``<axis>`` is
    three finite numbers, not all zero; every ``<origin>`` is finite with every ``xyz`` coordinate within ±:data:`MAX_OFFSET`
    [m]; ``<limit>`` values are numbers.

    Args:
        text: the URDF document.
        name: the robot's name for the messages (file stem or bundled name).

    Raises:
        DescriptionError: the first problem found, naming the link or joint, the attribute and its value.
    """
    if not isinstance(text, str) or not text.strip():
        raise DescriptionError(f"robot {name!r}: the URDF is empty", name)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, column = exc.position
        hint = " (the file looks truncated)" if "no element found" in str(exc) or "unclosed" in str(exc) else ""
        raise DescriptionError(f"robot {name!r}: the URDF is not well-formed XML at line {line}, column {column}: "
                               f"{exc}{hint}", name) from None
    if root.tag != "robot":
        raise DescriptionError(f"robot {name!r}: the URDF's top element is <{root.tag}>, not <robot>", root.tag)
    who = repr(name) if root.get("name") in (None, name) else f"{name!r} (<robot name={root.get('name')!r}>)"
    links = _named(root.findall("link"), "link", who)
    joints = _named(root.findall("joint"), "joint", who)
    if not links:
        raise DescriptionError(f"robot {who}: the URDF has no <link>", name)
    if len(joints) > MAX_JOINTS:
        raise DescriptionError(f"robot {who}: {len(joints)} joints, more than the {MAX_JOINTS} stridyn accepts",
                               len(joints))
    for link_name, link in links.items():
        for inertial in link.findall("inertial"):
            _check_inertial(inertial, f"robot {who}: link {link_name!r}")
    for joint_name, joint in joints.items():
        _check_joint(joint, f"robot {who}: joint {joint_name!r}", links)
    for top in root:  # every <origin>: of a joint, an inertial, a visual, a collision
        for inner in top.iter():
            for origin in inner.findall("origin"):
                place = f"{top.tag} {top.get('name')!r}" + ("" if inner is top else f" <{inner.tag}>")
                _check_origin(origin, f"robot {who}: {place}")
    _check_tree(links, joints, who)


def _named(elements: list[ET.Element], kind: str, robot: str) -> dict[str, ET.Element]:
    out: dict[str, ET.Element] = {}
    for element in elements:
        label = element.get("name")
        if not label:
            raise DescriptionError(f"robot {robot}: a <{kind}> has no name", kind)
        if label in out:
            raise DescriptionError(f"robot {robot}: two {kind}s are named {label!r}", label)
        out[label] = element
    return out


def _numbers(element: ET.Element, attribute: str, count: int, where: str, default: str | None = None) -> np.ndarray:
    """``count`` finite numbers of one attribute (``xyz="0 0 1"``)."""
    text = element.get(attribute, default)
    if text is None:
        raise DescriptionError(f"{where}: <{element.tag}> has no {attribute}", element.tag)
    parts = text.split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise DescriptionError(f"{where}: <{element.tag} {attribute}={text!r}> is not {count} number"
                               f"{'s' if count > 1 else ''}", text) from None
    if len(values) != count:
        raise DescriptionError(f"{where}: <{element.tag} {attribute}={text!r}> has {len(values)} values, "
                               f"expected {count}", text)
    if not all(math.isfinite(v) for v in values):
        raise DescriptionError(f"{where}: <{element.tag} {attribute}={text!r}> is not finite", text)
    return np.array(values)


def _check_inertial(inertial: ET.Element, where: str) -> None:
    where = f"{where} <inertial>"
    mass_el = inertial.find("mass")
    if mass_el is None:
        raise DescriptionError(f"{where} has no <mass>", where)
    mass = float(_numbers(mass_el, "value", 1, where)[0])
    if mass < 0:
        raise DescriptionError(f"{where} has negative mass {mass!r} kg", mass)
    inertia_el = inertial.find("inertia")
    if inertia_el is None:
        raise DescriptionError(f"{where} has no <inertia>", where)
    for attribute in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        _numbers(inertia_el, attribute, 1, where)


def _check_joint(joint: ET.Element, where: str, links: dict[str, ET.Element]) -> None:
    kind = joint.get("type")
    if kind not in JOINT_TYPES:
        raise DescriptionError(f"{where}: type {kind!r} is not a URDF joint type ({', '.join(JOINT_TYPES)})", kind)
    for end in ("parent", "child"):
        el = joint.find(end)
        link = None if el is None else el.get("link")
        if not link:
            raise DescriptionError(f"{where} has no <{end} link=...>", end)
        if link not in links:
            raise DescriptionError(f"{where}: its {end} link {link!r} is not a <link> of the robot", link)
    axis = joint.find("axis")
    if axis is not None and kind not in ("fixed", "floating"):
        xyz = _numbers(axis, "xyz", 3, where, default="1 0 0")
        if not np.linalg.norm(xyz) > 1e-12:
            raise DescriptionError(f"{where}: <axis xyz={axis.get('xyz')!r}> is zero: a {kind} joint needs a "
                                   "direction", axis.get("xyz"))
    limit = joint.find("limit")
    if limit is not None:
        for attribute in ("lower", "upper", "effort", "velocity"):
            if limit.get(attribute) is not None:
                value = float(_numbers(limit, attribute, 1, where)[0])
                if attribute in ("effort", "velocity") and value < 0:
                    raise DescriptionError(f"{where}: <limit {attribute}={value!r}> is negative", value)


def _check_origin(origin: ET.Element, where: str) -> None:
    xyz = _numbers(origin, "xyz", 3, where, default="0 0 0")
    _numbers(origin, "rpy", 3, where, default="0 0 0")
    if np.abs(xyz).max() > MAX_OFFSET:
        raise DescriptionError(f"{where}: <origin xyz={origin.get('xyz')!r}> has a coordinate farther than "
                               f"{MAX_OFFSET:g} m from its frame", origin.get("xyz"))


def _check_tree(links: dict[str, ET.Element], joints: dict[str, ET.Element], robot: str) -> None:
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for joint_name, joint in joints.items():
        parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
        if child in parent_of:
            raise DescriptionError(f"robot {robot}: link {child!r} is the child of two joints ({parent_of[child]!r} "
                                   f"and {joint_name!r}): a closed loop, which a URDF tree cannot describe", child)
        parent_of[child] = joint_name
        children.setdefault(parent, []).append(child)
    roots = [link for link in links if link not in parent_of]
    if not roots:
        raise DescriptionError(f"robot {robot}: every link is some joint's child: the joints form a closed loop",
                               robot)
    if len(roots) > 1:
        raise DescriptionError(f"robot {robot}: {len(roots)} root links ({', '.join(map(repr, roots[:5]))}"
                               f"{', ...' if len(roots) > 5 else ''}): a URDF has one root, every other link "
                               "hangs from a joint", roots)
    depth = {roots[0]: 0}
    stack = [roots[0]]
    while stack:
        link = stack.pop()
        for child in children.get(link, ()):
            depth[child] = depth[link] + 1
            if depth[child] > MAX_DEPTH:
                raise DescriptionError(f"robot {robot}: link {child!r} is more than {MAX_DEPTH} joints from the "
                                       f"root {roots[0]!r}", child)
            stack.append(child)
    unreachable = [link for link in links if link not in depth]
    if unreachable:
        raise DescriptionError(f"robot {robot}: links {', '.join(map(repr, unreachable[:5]))} are not below the "
                               f"root {roots[0]!r}: their joints form a closed loop", unreachable)


def check_body_inertias(model, name: str) -> None:
    """Refuse non-physical bodies, which Pinocchio's URDF parser accepts: for each body a joint moves
    (its links fixed together summed, as ``model.inertias``), a negative or non-finite mass [kg], or a
    rotational inertia [kg m^2] about the centre of mass that is not positive semi-definite or violates
    the triangle inequality (to a relative 1e-9 of the largest principal moment).

    Args:
        model: the Pinocchio ``Model`` built from the URDF.
        name: the robot's name for the message.

    Raises:
        DescriptionError: naming the joint that moves the body and the offending values.
    """
    for jid in range(1, model.njoints):
        inertia = model.inertias[jid]
        mass, moments = inertia.mass, np.linalg.eigvalsh(inertia.inertia)
        tol = 1e-9 * max(1.0, float(np.abs(moments).max()))
        bad = None
        if not (np.isfinite(mass) and np.isfinite(moments).all()):
            bad = "is not finite"
        elif mass < 0:
            bad = f"has negative mass {mass!r} kg"
        elif moments.min() < -tol or 2 * moments.max() > moments.sum() + tol:
            bad = f"has non-physical principal moments {moments.tolist()} kg m^2"
        if bad:
            raise DescriptionError(f"robot {name!r}: the body moved by joint {model.names[jid]!r} {bad}",
                                   model.names[jid])


@contextlib.contextmanager
def cpp_stderr() -> Iterator[list[str]]:
    """Capture what C++ code writes on file descriptor 2 during the block (urdfdom's reasons), into
    the yielded list's one string once the block ends; the text is also written on to ``sys.stderr``,
    so warnings of a successful parse are not lost."""
    said: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no fd 2 (a daemon) or no sys.stderr: nothing to capture
        yield said
        return
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield said
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            said.append(tmp.read(64_000).decode("utf-8", "replace").strip())
            if said[0] and sys.stderr is not None:
                print(said[0], file=sys.stderr)
