"""Vehicle views: the one entry per vehicle that rendering needs (VIEWS).

A view names the vehicle's MJCF (its own asset for MuJoCo vehicles, a kinematic puppet from render/assets/ for the
analytic ones), the arena it is shown in, its default camera, how recorded pose units map to render metres, and
small functions of one recorded tick (a `Sample`) that give the reference point to draw, the observer's estimated pose
(a translucent ghost), a commanded attitude (a second ghost), control-surface deflections and the caption's key error.

Every function reads only recorded quantities (pose, r, u, x, sig/*) and the resolved scenario (config.json), so the
same frames come out in the loop and from a saved run. Adding a vehicle to rendering = adding one entry to VIEWS.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from mjtestbed.errors import ConfigError
from mjtestbed.models.rotations import euler_to_matrix, euler_to_quat


@dataclass
class Sample:
    """One recorded control tick. pose (7,): position (pose units) + quaternion w-first, z-up world."""

    t: float
    pose: np.ndarray
    r: np.ndarray
    u: np.ndarray
    x: np.ndarray
    sig: Mapping[str, np.ndarray]      # recorded signals, keys without the "sig/" prefix


@dataclass
class RunInfo:
    """What a view may read besides a sample: the resolved scenario (Scenario.to_dict() / config.json) and the
    names of the recorded arrays ({"x": (...), "u": (...), "r": (...), ...})."""

    config: dict
    names: dict

    @property
    def scenario(self) -> str:
        return str(self.config.get("name", "?"))

    @property
    def vehicle(self) -> str:
        return str(self.config.get("vehicle", "?"))

    def index(self, array: str, name: str) -> int | None:
        names = list(self.names.get(array) or ())
        return names.index(name) if name in names else None

    def param(self, dotted: str, default=None):
        v = self.config
        for key in dotted.split("."):
            if not isinstance(v, dict) or key not in v:
                return default
            v = v[key]
        return default if v is None else v


Fn = Callable[[Sample, RunInfo], object]


@dataclass(frozen=True)
class VehicleView:
    """How one vehicle is rendered.

    asset: (package, resource path) of the vehicle MJCF; root_joint: its own root joint (dropped: the scene floats
    the attachment frame). arena: "ground", "sea" or "sky" (render.scenes). camera: default camera.
    scale: render metres per pose unit; recentre: subtract the first frame's position (keeps coordinates small for
    vehicles that fly at altitude). length: vehicle length in m (sizes trails and markers). floor_z: floor or deck
    height in render metres; deck_cell: grid cell of the floor/deck in m. fixed_camera: (position, target) of the
    arena's world-fixed 'fixed' camera in render metres.
    reference(s, info) -> (3,) reference point in pose units, or None. estimate(s, info) -> (7,) estimated pose
    (pose units), or None. command(s, info) -> (7,) commanded pose, or None. surfaces: joint names in the asset;
    deflect(s, info) -> angles (rad) for them. caption(s, info) -> the key-error line of the overlay.
    """

    asset: tuple[str, str]
    root_joint: str = "root"
    arena: str = "ground"
    camera: str = "track"
    scale: float = 1.0
    recentre: bool = False
    length: float = 1.0
    floor_z: float = 0.0
    deck_cell: float = 1.0
    extent: float = 12.0
    fixed_camera: tuple[tuple[float, float, float], tuple[float, float, float]] = ((-7.0, -7.0, 6.0), (0.0, 0.0, 1.5))
    reference: Fn | None = None
    estimate: Fn | None = None
    command: Fn | None = None
    surfaces: tuple[str, ...] = ()
    deflect: Fn | None = None
    caption: Fn | None = None
    floor: Callable[[RunInfo], float] | None = None
    # strip(s, info) -> {label with unit: value}: signals too small to see on the vehicle, drawn as an instrument
    # strip over the last strip_window s in a corner of the frame (render.video.draw_strip)
    strip: Callable[[Sample, RunInfo], dict[str, float]] | None = None
    strip_window: float = 10.0
    # extra cameras on the vehicle's attachment frame: (name, position in body axes, target in body axes), mode
    # trackcom (follows the vehicle, world-fixed orientation); named '<vehicle>/<name>' like the asset's own
    cameras: tuple[tuple[str, tuple[float, float, float], tuple[float, float, float]], ...] = ()

    def floor_height(self, info: RunInfo | None) -> float:
        """Floor/deck height in render metres: floor(info) when the view has it (run-dependent), else floor_z."""
        if self.floor is not None and info is not None:
            return float(self.floor(info))
        return self.floor_z


def _pos_error_caption(s: Sample, info: RunInfo, ref) -> str:
    if ref is None:
        return ""
    return f"|position error| = {np.linalg.norm(s.pose[:3] - ref):.3f} m"


# --- quadrotor: its own MJCF; reference r_x, r_y, r_z is a world point (z up) -------------------------------------

def _quad_reference(s: Sample, info: RunInfo):
    return np.asarray(s.r[:3], dtype=float)


# --- torpedo UUV: its own MJCF; reference and estimates in Fossen's NED ----------------------------------------------

def _ned_point(p) -> np.ndarray:
    return np.array([p[0], -p[1], -p[2]], dtype=float)       # NED -> z-up (models.uuv.ned_to_zup, positions)


def _uuv_reference(s: Sample, info: RunInfo):
    i = info.index("r", "x_d")
    return None if i is None else _ned_point(s.r[i:i + 3])


def _uuv_estimate(s: Sample, info: RunInfo):
    """Ghost from the observer's estimate of chi_1 = eta = (NED x, y, z, phi, theta, psi): the scheme's chi1_hat
    (controllers.uuv_ppc; eta_hat accepted too). None for schemes without an observer (state feedback)."""
    eta = s.sig.get("chi1_hat", s.sig.get("eta_hat"))
    if eta is None or np.shape(eta)[0] < 6 or info.param("scheme", "").startswith("state-feedback"):
        return None
    q = euler_to_quat(float(eta[3]), float(eta[4]), float(eta[5]))
    return np.concatenate([_ned_point(eta[:3]), [q[0], q[1], -q[2], -q[3]]])   # ned_to_zup for the quaternion


def _uuv_floor(info: RunInfo) -> float:
    """Sea floor 10 m below the deepest point of the run: the reference beta_d,z = A sin(w t) + c t + o
    (scenarios.uuv.UUVSetup) over the duration, or the initial depth."""
    a, c, o = (info.param(f"setup.{k}", (0.0, 0.0, 0.0))[2] for k in ("amplitude", "rate", "offset"))
    z0 = info.param("setup.initial_position", (0.0, 0.0, 0.0))[2]
    T = float(info.param("duration", 0.0))
    depth = max(float(z0), max(o, o + c * T) + abs(a), 2.0)
    return -(depth + 10.0)


# --- FAHV: puppet; pose units are 1000 ft (models.fahv.POSE_SCALE) -----------------------------------------------

def _fahv_reference(s: Sample, info: RunInfo):
    from mjtestbed.models.fahv import POSE_SCALE

    i = info.index("r", "h_d")
    if i is None:
        return None
    h0 = float(info.param("plant_params.h0", 85000.0))
    return np.array([s.pose[0], 0.0, (float(s.r[i]) - h0) * POSE_SCALE])


def _fahv_estimate(s: Sample, info: RunInfo):
    """The reduced-order observer estimates gamma and alpha (sig x_hat); pitch theta_hat = gamma_hat + alpha_hat at
    the measured position (h is measured), as in FahvPlant.pose()."""
    xh = s.sig.get("x_hat")
    if xh is None or np.shape(xh)[0] < 2:
        return None
    return np.concatenate([s.pose[:3], euler_to_quat(0.0, -(float(xh[0]) + float(xh[1])), 0.0)])


def _fahv_deflect(s: Sample, info: RunInfo):
    i = info.index("u", "delta_e")
    de = 0.0 if i is None else float(s.u[i])
    lim = info.param("plant_params.de_limit")
    if lim is not None:
        de = min(max(de, -float(lim)), float(lim))
    k_ec = info.param("plant_params.k_ec")
    if k_ec is None:
        cl_de, cl_dc = info.param("plant_params.CL_de"), info.param("plant_params.CL_dc")
        k_ec = -float(cl_de) / float(cl_dc) if cl_de is not None and cl_dc else 0.0
    dc = float(k_ec) * de
    return (de, de, dc, dc)


def _fahv_caption(s: Sample, info: RunInfo, ref) -> str:
    """Tracking errors (pitch and the flexible modes are in the instrument strip, _fahv_strip)."""
    iv, ih = info.index("r", "V_d"), info.index("r", "h_d")
    jv, jh = info.index("x", "V"), info.index("x", "h")
    if None in (iv, ih, jv, jh):
        return ""
    return f"V - V_d = {s.x[jv] - s.r[iv]:+8.2f} ft/s   h - h_d = {s.x[jh] - s.r[ih]:+8.2f} ft"


def _fahv_strip(s: Sample, info: RunInfo) -> dict[str, float]:
    """Pitch theta = gamma + alpha and the flexible modes eta_1..eta_3 (the puppet is rigid, and pitch changes by
    fractions of a degree): what the side camera cannot show by itself."""
    out = {}
    jg, ja = info.index("x", "gamma"), info.index("x", "alpha")
    if None not in (jg, ja):
        out["pitch [deg]"] = math.degrees(float(s.x[jg] + s.x[ja]))
    for i in (1, 2, 3):
        j = info.index("x", f"eta{i}")
        if j is not None:
            out[f"eta{i} [-]"] = float(s.x[j])
    return out


# --- NSV: puppet; attitude-only plant, pose in m along the held flight path ----------------------------------------

def nsv_quat(alpha: float, beta: float, mu: float, gamma: float, chi: float) -> np.ndarray:
    """z-up rendering quaternion of the NSV body for aerodynamic angles (alpha, beta, mu) and the held flight path
    (gamma, chi): the composition of models.nsv.NSVPlant.pose(), R = T Rz(chi)Ry(gamma)Rx(mu) R_wb(alpha, beta) T."""
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    r_wb = np.array([[ca * cb, sb, sa * cb], [-ca * sb, cb, -sa * sb], [-sa, 0.0, ca]])
    t_flip = np.diag([1.0, -1.0, -1.0])
    r = t_flip @ euler_to_matrix(mu, gamma, chi) @ r_wb @ t_flip
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, r.reshape(-1))
    return q


def _nsv_command(s: Sample, info: RunInfo):
    """Commanded attitude (alpha_c, beta_c, mu_c) as a second ghost at the true position."""
    i = info.index("r", "alpha_c")
    if i is None:
        return None
    a, b, m = (float(v) for v in s.r[i:i + 3])
    q = nsv_quat(a, b, m, float(info.param("plant_params.gamma", 0.0)), float(info.param("plant_params.chi", 0.0)))
    return np.concatenate([s.pose[:3], q])


def _nsv_deflect(s: Sample, info: RunInfo):
    lim = math.radians(float(info.param("plant_params.delta_limit_deg", 20.0)))
    out = []
    for name in ("delta_a", "delta_e", "delta_r"):        # joints: elevon_right, elevon_left, rudder
        i = info.index("u", name)
        out.append(0.0 if i is None else min(max(float(s.u[i]), -lim), lim))
    return tuple(out)


def _nsv_caption(s: Sample, info: RunInfo, ref) -> str:
    parts = []
    for ang in ("alpha", "beta", "mu"):
        i, j = info.index("r", f"{ang}_c"), info.index("x", ang)
        if i is not None and j is not None:
            parts.append(f"e_{ang} = {math.degrees(s.x[j] - s.r[i]):+6.2f} deg")
    return "  ".join(parts)


VIEWS: dict[str, VehicleView] = {
    "quadrotor": VehicleView(
        asset=("mjtestbed.models", "assets/quadrotor.xml"), arena="ground", camera="quadrotor/chase", length=0.9,
        extent=12.0, deck_cell=1.0, fixed_camera=((-7.0, -7.0, 6.0), (0.0, 0.0, 1.5)),
        cameras=(("chase", (-1.6, -1.9, 1.1), (0.0, 0.0, 0.0)), ("side", (0.0, -3.2, 0.3), (0.0, 0.0, 0.0))),
        reference=_quad_reference, caption=_pos_error_caption),
    "uuv": VehicleView(
        asset=("mjtestbed.models", "assets/torpedo.xml"), arena="sea", camera="uuv/chase", length=1.6,
        cameras=(("chase", (-2.6, -2.4, 1.1), (-0.2, 0.0, 0.0)), ("side", (0.0, -3.6, 0.2), (0.0, 0.0, 0.0))),
        floor_z=-12.0, floor=_uuv_floor, deck_cell=4.0, extent=30.0,
        fixed_camera=((10.0, -38.0, 0.0), (36.0, 0.0, -12.0)), reference=_uuv_reference, estimate=_uuv_estimate, caption=_pos_error_caption),
    "fahv": VehicleView(
        asset=("mjtestbed.render", "assets/fahv_puppet.xml"), arena="sky", camera="fahv/chase", scale=304.8,
        recentre=True, length=30.5, floor_z=-900.0, deck_cell=400.0, extent=400.0,
        fixed_camera=((400.0, -800.0, -60.0), (400.0, 0.0, 0.0)),
        reference=_fahv_reference, estimate=_fahv_estimate,
        surfaces=("elevator_left", "elevator_right", "canard_left", "canard_right"), deflect=_fahv_deflect,
        caption=_fahv_caption, strip=_fahv_strip),
    "nsv": VehicleView(
        asset=("mjtestbed.render", "assets/nsv_puppet.xml"), arena="sky", camera="nsv/chase", scale=1.0,
        recentre=True, length=61.0, floor_z=-1500.0, deck_cell=800.0, extent=500.0,
        fixed_camera=((600.0, -1500.0, -100.0), (600.0, 0.0, 0.0)),
        command=_nsv_command, surfaces=("elevon_right", "elevon_left", "rudder"), deflect=_nsv_deflect,
        caption=_nsv_caption),
}


def get_view(vehicle: str) -> VehicleView:
    if vehicle not in VIEWS:
        raise ConfigError(f"render: no view for vehicle {vehicle!r}; available: {', '.join(VIEWS)}")
    return VIEWS[vehicle]


def surface_angles(view: VehicleView, s: Sample, info: RunInfo) -> Sequence[float]:
    if not view.surfaces or view.deflect is None:
        return ()
    return view.deflect(s, info)
