"""Tools on a tugdp run, installed beside the nodes: `ros2 run tugdp_analysis <tool>`."""
