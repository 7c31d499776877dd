"""MuJoCo's C API for compiled code: the shared library the mujoco package loaded, made visible to numba's linker,
and the functions the kernels call, declared by symbol name (so the kernels that call them cache on disk like any
other). mjModel* and mjData* travel as integers (MjModel._address, MjData._address); MjData arrays as numpy views.
"""

from __future__ import annotations

import glob
import os

import mujoco
from llvmlite import binding
from numba import types


def _load_mujoco_library() -> None:
    libs = sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco*")))
    if not libs:
        raise ImportError("the mujoco package's shared library (libmujoco*) was not found")
    binding.load_library_permanently(libs[0])


_load_mujoco_library()
_P = types.uintp
_MD = types.void(_P, _P)
mj_step = types.ExternalFunction("mj_step", _MD)
mj_step1 = types.ExternalFunction("mj_step1", _MD)
mj_step2 = types.ExternalFunction("mj_step2", _MD)
mj_fwdPosition = types.ExternalFunction("mj_fwdPosition", _MD)
mj_fwdVelocity = types.ExternalFunction("mj_fwdVelocity", _MD)
mj_fwdActuation = types.ExternalFunction("mj_fwdActuation", _MD)
mj_fwdAcceleration = types.ExternalFunction("mj_fwdAcceleration", _MD)
mj_fwdConstraint = types.ExternalFunction("mj_fwdConstraint", _MD)
mj_factorM = types.ExternalFunction("mj_factorM", _MD)
mj_integratePos = types.ExternalFunction("mj_integratePos", types.void(_P, _P, _P, types.float64))
mju_quat2Mat = types.ExternalFunction("mju_quat2Mat", types.void(_P, _P))
