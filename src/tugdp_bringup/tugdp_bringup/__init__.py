"""tugdp's launch files (share/tugdp_bringup/launch): `ros2 launch tugdp_bringup berthing.launch.py`."""
