"""Headless chromium (Debian's, through playwright) for the browser tests of stridyn.viz.

``chromium`` is a session fixture: one browser, a fresh ``--user-data-dir``, the flags the issue
prescribes. Without a browser the tests skip locally but FAIL under ``CI=true`` (``.ci/run`` installs
it). :class:`MeshcatPage` opens a meshcat page, waits until the scene's geometry has arrived (a JS
condition on the viewer's three.js scene, not a timer), and reads the scene tree and pixels.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--enable-unsafe-swiftshader"]
VIEWPORT = {"width": 800, "height": 600}

# Every object of the three.js scene under meshcat's /meshcat root: its path (names joined by "/"),
# whether it is a mesh / line and visible all the way up, and its position in meshcat's world frame
# (z up; the /meshcat node's own transform - the camera re-centring - taken out).
_SCENE_JS = """
() => {
  const root = viewer.scene.getObjectByName("meshcat");
  if (!root) return [];
  root.updateMatrixWorld(true);
  const inv = root.matrixWorld.clone().invert();
  const out = [];
  const walk = (o, path, visible) => {
    const vis = visible && o.visible;
    if (o.isMesh || o.isLine || o.isPoints) {
      const m = inv.clone().multiply(o.matrixWorld).elements;
      out.push({path: path, kind: o.isMesh ? "mesh" : (o.isLine ? "line" : "points"), visible: vis,
                position: [m[12], m[13], m[14]]});
    }
    for (const c of o.children) walk(c, c.name ? path + "/" + c.name : path, vis);
  };
  walk(root, "/meshcat", true);
  return out;
}
"""


def _browser_executable() -> str | None:
    for name in ("/usr/bin/chromium", shutil.which("chromium") or "", shutil.which("chromium-browser") or ""):
        if name and Path(name).is_file():
            return name
    return None


@pytest.fixture(scope="session")
def chromium(tmp_path_factory):
    """A headless chromium browser context (session-wide)."""
    exe = _browser_executable()
    if exe is None:
        msg = "chromium is not installed (apt-get install chromium)"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"{msg}; under CI=true the browser test must run")
        pytest.skip(msg)
    from playwright.sync_api import sync_playwright

    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(profile), executable_path=exe, args=CHROMIUM_ARGS,  # profile = a fresh --user-data-dir
            headless=True, viewport=VIEWPORT)
        try:
            yield context
        finally:
            context.close()


class MeshcatPage:
    """A meshcat page in the browser, with helpers to wait for, inspect and photograph its scene."""

    def __init__(self, page):
        self.page = page
        self.errors: list[str] = []
        page.on("pageerror", lambda exc: self.errors.append(str(exc)))

    def open(self, url: str, *, min_objects: int, timeout_ms: int = 60_000, pause: bool = False) -> list[dict]:
        """Load ``url``, wait until at least ``min_objects`` meshes/lines are under /meshcat and the
        scene has settled; ``pause`` stops a playing animation first (it would never settle)."""
        self.page.goto(url)
        self.page.wait_for_function(
            """(n) => { if (!window.viewer || !viewer.scene) return false;
                        if (n === 0) return true;
                        const root = viewer.scene.getObjectByName("meshcat"); if (!root) return false;
                        let k = 0; root.traverse(o => { if (o.isMesh || o.isLine) k++; }); return k >= n; }""",
            arg=min_objects, timeout=timeout_ms)
        if pause:
            self.page.evaluate("() => viewer.animator.pause()")
        return self.settled(timeout_ms)

    def settled(self, timeout_ms: int = 30_000, quiet_ms: int = 300) -> list[dict]:
        """The scene once it stops changing: objects and transforms arrive as separate, asynchronous
        messages, so having all objects does not yet mean having all placements."""
        import time

        deadline = time.monotonic() + timeout_ms / 1000
        last, stable_since = self.objects(), time.monotonic()
        while time.monotonic() < deadline:
            self.page.wait_for_timeout(50)
            now = self.objects()
            if now != last:
                last, stable_since = now, time.monotonic()
            elif time.monotonic() - stable_since >= quiet_ms / 1000:
                return now
        return last

    def wait_for(self, js_condition: str, arg=None, timeout_ms: int = 30_000) -> None:
        self.page.wait_for_function(js_condition, arg=arg, timeout=timeout_ms)

    def objects(self) -> list[dict]:
        return self.page.evaluate(_SCENE_JS)

    def render(self) -> None:
        """Force a frame so the canvas shows the current scene (meshcat renders on demand)."""
        self.page.evaluate("() => { viewer.set_dirty(); viewer.render(); }")

    def screenshot(self, path: Path) -> np.ndarray:
        """Render, save a PNG at ``path`` and return it as an (h, w, 3) uint8 array."""
        from PIL import Image

        self.render()
        png = self.page.screenshot(path=str(path))
        print(f"screenshot: {path}")
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))

    @staticmethod
    def changed(a: np.ndarray, b: np.ndarray, threshold: int = 30) -> np.ndarray:
        """Mask of pixels whose colour differs by more than ``threshold`` (max over channels)."""
        return np.abs(a.astype(int) - b.astype(int)).max(axis=2) > threshold


@pytest.fixture
def meshcat_page(chromium):
    page = chromium.new_page()
    try:
        yield MeshcatPage(page)
    finally:
        page.close()
