# nerf-nav on the official ROS 2 Jazzy image: the real `ros2` CLI, `ros2 bag`
# (with the MCAP storage plugin) and the whole node graph.
#   docker build -t nerf-nav --build-arg TORCH_INDEX_URL=<PyTorch's CPU wheel index> .
#   docker run --rm -it nerf-nav python3 scripts/launch.py --scenario tiny.yaml
#   docker run --rm -it nerf-nav ros2 bag info bags/sample
# Ubuntu 24.04 / Python 3.12 here: ROS comes from apt (not the PyPI wheels the
# native setup uses), and numpy stays the apt 1.26 that the ROS message
# extensions were compiled against.
FROM ros:jazzy-ros-base

ENV DEBIAN_FRONTEND=noninteractive PIP_NO_CACHE_DIR=1 PYTHONUNBUFFERED=1
RUN apt-get update && apt-get install -y --no-install-recommends \
      python3-pip python3-venv python3-colcon-common-extensions \
      python3-numpy python3-scipy python3-opencv python3-skimage python3-matplotlib \
      python3-yaml python3-tqdm python3-pytest \
      ros-jazzy-rosbag2-storage-mcap ros-jazzy-ros2bag ros-jazzy-nav-msgs ros-jazzy-sensor-msgs \
      libegl1 libgl1-mesa-dri libegl-mesa0 \
    && rm -rf /var/lib/apt/lists/*

# Python packages not in apt; a venv that sees the system (ROS, numpy) packages.
# torch is pinned; TORCH_INDEX_URL names the wheel index it comes from. Pass PyTorch's
# CPU wheel index (see PyTorch's install page) to get the CPU build; left empty,
# pip's default index is used, whose Linux torch wheel is the much larger CUDA build.
ARG TORCH_INDEX_URL=""
RUN python3 -m venv --system-site-packages /opt/nerf_nav_venv \
 && /opt/nerf_nav_venv/bin/pip install 'numpy<2' \
 && /opt/nerf_nav_venv/bin/pip install torch==2.13.0 ${TORCH_INDEX_URL:+--index-url "$TORCH_INDEX_URL"} \
 && /opt/nerf_nav_venv/bin/pip install 'numpy<2' moderngl==5.13.0 pytorch-msssim==1.0.0 \
      rosbags==0.11.9 mcap==1.6.0 pytest-timeout==2.4.0 numba==0.68.0 pycolmap==4.2.1 \
      dask==2026.8.0 distributed==2026.8.0
ENV PATH=/opt/nerf_nav_venv/bin:$PATH

WORKDIR /nerf_nav
COPY . /nerf_nav
RUN . /opt/ros/jazzy/setup.sh \
 && cd ros_ws && colcon build --symlink-install --cmake-args -DBUILD_TESTING=OFF

ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
COPY <<'ENTRY' /entrypoint.sh
#!/bin/bash
set -e
source /opt/ros/jazzy/setup.bash
source /nerf_nav/ros_ws/install/setup.bash
exec "$@"
ENTRY
RUN chmod +x /entrypoint.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["bash"]
