# rosdep keys tugdp's package.xml files use that rosdistro's rosdep/python.yaml does not define
# (checked against ros/rosdistro of 2026-08-22): each installed with pip at the version
# requirements.lock pins. tests/test_rosdep.py holds this file, the package.xml files and the
# lock together. To use it on a ROS 2 Jazzy install:
#   echo "yaml file://$PWD/rosdep/tugdp.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-tugdp.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
python3-distributed:
  debian:
    pip:
      packages: [distributed]
  ubuntu:
    pip:
      packages: [distributed]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-optuna-pip:
  debian:
    pip:
      packages: [optuna]
  ubuntu:
    pip:
      packages: [optuna]
python3-osqp-pip:
  debian:
    pip:
      packages: [osqp]
  ubuntu:
    pip:
      packages: [osqp]
