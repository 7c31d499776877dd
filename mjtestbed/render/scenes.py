"""Render scenes: a vehicle's MJCF attached into an arena with dm_control's mjcf (the vehicle files stay free of
scenery). The vehicle's own root joint is replaced by a free joint on the attachment frame, so a scene's
qpos[0:7] is the vehicle pose (position, quaternion w-first) and nothing is simulated: poses come from a plant or
from a saved run."""

from __future__ import annotations

from importlib import resources

import mujoco
from dm_control import mjcf

from mjtestbed.errors import ConfigError

# vehicle -> (asset file, name of the vehicle's root joint to drop)
VEHICLE_ASSETS = {
    "quadrotor": ("quadrotor.xml", "root"),
}


def _arena(extent: float) -> mjcf.RootElement:
    arena = mjcf.RootElement(model="arena")
    arena.visual.headlight.ambient = (0.35, 0.35, 0.35)
    arena.visual.headlight.diffuse = (0.5, 0.5, 0.5)
    arena.asset.add("texture", name="sky", type="skybox", builtin="gradient", rgb1=(0.55, 0.7, 0.9),
                    rgb2=(0.1, 0.15, 0.25), width=256, height=256)
    grid = arena.asset.add("texture", name="grid", type="2d", builtin="checker", rgb1=(0.22, 0.25, 0.28),
                           rgb2=(0.3, 0.33, 0.36), width=256, height=256, mark="edge", markrgb=(0.6, 0.6, 0.6))
    arena.asset.add("material", name="floor", texture=grid, texrepeat=(extent, extent), reflectance=0.0)
    arena.worldbody.add("geom", name="floor", type="plane", size=(extent, extent, 0.1), material="floor",
                        contype=0, conaffinity=0)
    arena.worldbody.add("light", pos=(0, 0, 12), dir=(0, 0, -1), diffuse=(0.6, 0.6, 0.6), directional=True)
    arena.worldbody.add("camera", name="fixed", pos=(-7.0, -7.0, 6.0), xyaxes=(1, -1, 0, 0.4, 0.4, 1))
    return arena


def vehicle_scene(vehicle: str, *, extent: float = 12.0) -> mujoco.MjModel:
    """Compiled arena + vehicle. Cameras: 'fixed' (arena) and the vehicle's own, prefixed '<vehicle>/'."""
    if vehicle not in VEHICLE_ASSETS:
        raise ConfigError(f"render: no scene for vehicle {vehicle!r}; available: {', '.join(VEHICLE_ASSETS)}")
    asset, root_joint = VEHICLE_ASSETS[vehicle]
    path = resources.files("mjtestbed.models").joinpath(f"assets/{asset}")
    model = mjcf.from_path(str(path))
    model.model = vehicle
    joint = model.find("joint", root_joint)
    if joint is not None:
        joint.remove()
    for act in list(model.actuator.all_children()):
        act.remove()
    arena = _arena(extent)
    frame = arena.worldbody.attach(model)
    frame.add("freejoint", name="pose")
    scene = mujoco.MjModel.from_xml_string(arena.to_xml_string(), assets=arena.get_assets())
    scene.vis.global_.offwidth, scene.vis.global_.offheight = 1920, 1088   # largest video size allowed
    return scene
