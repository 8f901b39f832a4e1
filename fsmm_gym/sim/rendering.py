"""Pictures of one simulation slot: RGB and depth frames offscreen, or MuJoCo's interactive viewer.

``SlotRenderer`` draws a slot's ``fsmm_gym.sim.physics.ContactPhysics`` from a camera of its MJCF
(default ``"overview"``: fixed in the world, looking down on platform, arm and wall) and makes
the contact force visible two ways:

* the wall's colour goes from its rest colour to red as the contact force rises from 0 to the
  reference force (the episode's current target);
* an arrow above the tip shows the wall's force on the tip (along -X), ``ARROW_M_PER_N`` metres
  per newton (50 N: 0.2 m).

Offscreen rendering (``"rgb_array"``, ``"depth_array"``) uses ``mujoco.Renderer``, created at the
first frame. MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported; on a
Linux machine without a display ``import fsmm_gym`` sets ``MUJOCO_GL=egl`` unless it is set
already (``osmesa`` also works where it is installed). ``"human"`` opens
``mujoco.viewer.launch_passive`` at the first ``render()`` and needs a display (else
``RenderingUnavailableError``); each ``render()`` call shows the current state.
"""

from __future__ import annotations

import os
import sys

import mujoco
import numpy as np

from fsmm_gym.errors import InvalidParameterError, RenderingUnavailableError
from fsmm_gym.sim.physics import ContactPhysics

RENDER_MODES = ("human", "rgb_array", "depth_array")
DEFAULT_CAMERA = "overview"
DEFAULT_SIZE = 480  # px, width and height (Gymnasium's MuJoCo envs)
ARROW_M_PER_N = 0.004  # m of arrow per N of contact force
ARROW_WIDTH_M = 0.008
ARROW_LIFT_M = 0.04  # m above the tip, so the arrow is not hidden by the arm
ARROW_RGBA = (1.0, 0.85, 0.1, 1.0)
PRESSED_RGBA = np.array([0.9, 0.05, 0.05, 1.0], np.float32)  # wall colour at the reference force
_WALL_GEOM, _TIP_SITE = "wall_surface", "ft_sensor"


def has_display() -> bool:
    """Whether a window can open: always on macOS and Windows, on Linux with X11 or Wayland."""
    return not sys.platform.startswith("linux") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def available_render_modes() -> tuple[str, ...]:
    """The modes that can work on this machine: ``RENDER_MODES``, less ``"human"`` without a display.

    This is what the envs declare in ``metadata["render_modes"]`` (Gymnasium's env checker renders
    every declared mode).
    """
    return RENDER_MODES if has_display() else tuple(m for m in RENDER_MODES if m != "human")


def _size(name: str, value: object) -> int:
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) and 0 < int(value) <= 4096
    if not ok:
        raise InvalidParameterError(name, value, "must be an integer number of pixels in [1, 4096]")
    return int(value)


class SlotRenderer:
    """Frames of one slot for one render mode.

    Args:
        mode: One of ``RENDER_MODES``.
        model: The slot's ``mujoco.MjModel`` (for the camera and the frame size).
        width: Frame width, px.
        height: Frame height, px.
        camera_name: A camera of the model's MJCF; ``None`` for ``DEFAULT_CAMERA``.

    Raises:
        InvalidParameterError: For an unknown mode or camera, or a size that is not a
            positive integer up to 4096.

    Nothing is opened before the first ``render``, as in Gymnasium's MuJoCo envs (whose
    checker makes an env of every declared mode).
    """

    def __init__(self, mode: str, model: mujoco.MjModel, width: int = DEFAULT_SIZE, height: int = DEFAULT_SIZE,
                 camera_name: str | None = None) -> None:
        if mode not in RENDER_MODES:
            raise InvalidParameterError("render_mode", mode, f"must be None or one of {RENDER_MODES}")
        self.mode, self.width, self.height = mode, _size("width", width), _size("height", height)
        name = DEFAULT_CAMERA if camera_name is None else camera_name
        self.camera = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, str(name))
        if self.camera < 0:
            cameras = [model.camera(i).name for i in range(model.ncam)]
            raise InvalidParameterError("camera_name", camera_name, f"not a camera of this model; cameras: {cameras}")
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None
        self._model: mujoco.MjModel | None = None

    def render(self, physics: ContactPhysics, reference_force: float) -> np.ndarray | None:
        """The frame of the slot's current state: (height, width, 3) uint8 RGB, (height, width)
        float32 depth in metres, or None for ``"human"`` (the viewer is updated).

        Args:
            physics: The slot (its ``model`` must be the one this renderer was made for).
            reference_force: Contact force at which the wall is drawn fully red, N (> 0).

        Raises:
            RenderingUnavailableError: No OpenGL context offscreen, or ``"human"`` without a display.
        """
        colour = self._wall_colour(physics, reference_force)
        if self.mode == "human":
            return self._show(physics, colour)
        renderer = self._offscreen(physics.model)
        renderer.update_scene(physics.data, camera=self.camera)
        scene = renderer.scene
        wall = physics.model.geom(_WALL_GEOM).id
        for i in range(scene.ngeom):
            if scene.geoms[i].objtype == mujoco.mjtObj.mjOBJ_GEOM and scene.geoms[i].objid == wall:
                scene.geoms[i].rgba[:] = colour
        if scene.ngeom < scene.maxgeom and physics.contact_force > 0.0:
            _force_arrow(scene.geoms[scene.ngeom], physics)
            scene.ngeom += 1
        return renderer.render()

    def close(self) -> None:
        """Free the OpenGL context or close the viewer window."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- internals ----------------------------------------------------------------------------
    @staticmethod
    def _wall_colour(physics: ContactPhysics, reference_force: float) -> np.ndarray:
        rest = physics.model.geom_rgba[physics.model.geom(_WALL_GEOM).id]
        s = float(np.clip(physics.contact_force / max(reference_force, 1e-9), 0.0, 1.0))
        return (1.0 - s) * rest + s * PRESSED_RGBA

    def _offscreen(self, model: mujoco.MjModel) -> mujoco.Renderer:
        if self._renderer is None or self._model is not model:
            self.close()
            try:
                self._renderer = mujoco.Renderer(model, self.height, self.width)
            except Exception as exc:  # the GL backends raise several types (RuntimeError, OSError, ...)
                backend = os.environ.get("MUJOCO_GL", "<unset>")
                raise RenderingUnavailableError(
                    f"render_mode={self.mode!r}: no OpenGL context with MUJOCO_GL={backend!r} ({exc}); "
                    "headless Linux needs MUJOCO_GL=egl (or osmesa) set before mujoco is first imported") from None
            if self.mode == "depth_array":
                self._renderer.enable_depth_rendering()
            self._model = model
        return self._renderer

    def _show(self, physics: ContactPhysics, colour: np.ndarray) -> None:
        if self._viewer is None:
            import mujoco.viewer

            if not has_display():
                raise RenderingUnavailableError(
                    "render_mode='human' needs a display (DISPLAY or WAYLAND_DISPLAY is not set); "
                    "use render_mode='rgb_array' (offscreen, MUJOCO_GL=egl) instead")

            try:
                self._viewer = mujoco.viewer.launch_passive(physics.model, physics.data)
            except Exception as exc:  # no GLFW window (or macOS outside mjpython)
                raise RenderingUnavailableError(f"render_mode='human': cannot open MuJoCo's viewer ({exc})") from None
            self._viewer.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            self._viewer.cam.fixedcamid = self.camera
        with self._viewer.lock():
            physics.model.geom_rgba[physics.model.geom(_WALL_GEOM).id] = colour  # visual only
            user = self._viewer.user_scn
            user.ngeom = 0
            if physics.contact_force > 0.0:
                _force_arrow(user.geoms[0], physics)
                user.ngeom = 1
        self._viewer.sync()
        return None


def _force_arrow(geom: mujoco.MjvGeom, physics: ContactPhysics) -> None:
    """Make ``geom`` the arrow of the wall's force on the tip (module docstring)."""
    tip = physics.data.site_xpos[physics.model.site(_TIP_SITE).id] + np.array([0.0, 0.0, ARROW_LIFT_M])
    end = tip + np.array([-ARROW_M_PER_N * physics.contact_force, 0.0, 0.0])
    mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                        np.asarray(ARROW_RGBA, np.float32))
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, ARROW_WIDTH_M, tip, end)
