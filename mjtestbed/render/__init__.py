"""Offscreen rendering (MUJOCO_GL defaults to egl, see mjtestbed/__init__.py), scenes, puppets, video and plots.

views.py   one VehicleView per vehicle (VIEWS): asset or puppet, arena, default camera, pose scale, and functions of
           a recorded tick giving the reference point, estimated-pose ghost, commanded-attitude ghost, control-surface
           angles and caption. Adding a vehicle to rendering = one entry.
scenes.py  dm_control mjcf composition: arena (ground / sea / sky) + vehicle on a free joint + translucent ghosts.
video.py   PoseRenderer (one scene state -> frame; segmentation; camera projection), VideoSession (samples -> frames
           through the view; trails; caption; MP4), frame_ticks (the runner's frame instants), gl_info.
replay.py  `mjtestbed render RUN_DIR`: the same frames from timeseries.npz, without simulating; --still for a PNG.
plots.py   the figures written with every run.
assets/    puppet MJCF of the analytic vehicles (FAHV, NSV).
"""
