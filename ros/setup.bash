# Makes the tablegrasp ROS packages visible to rospack, roslaunch, rosrun, rosmsg and rospy:
#   source build/ros/devel/setup.bash             (the build tree)
#   source PREFIX/share/tablegrasp/setup.bash     (after cmake --install build --prefix PREFIX)
# then: roslaunch tablegrasp tablegrasp.launch depth:=/your/depth/image_raw info:=/your/camera_info
_tablegrasp_here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ -d "$_tablegrasp_here/lib/tablegrasp" ]]; then  # build/ros/devel
  _tablegrasp_prefix="$_tablegrasp_here"
  _tablegrasp_python="$_tablegrasp_here/python"
else                                                   # PREFIX/share/tablegrasp
  _tablegrasp_prefix="$(cd "$_tablegrasp_here/../.." && pwd)"
  _tablegrasp_python="$_tablegrasp_here/python"
fi
export CMAKE_PREFIX_PATH="$_tablegrasp_prefix${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export ROS_PACKAGE_PATH="$_tablegrasp_prefix/share:${ROS_PACKAGE_PATH:-/usr/share}"
export PYTHONPATH="$_tablegrasp_python${PYTHONPATH:+:$PYTHONPATH}"
export PATH="$_tablegrasp_prefix/lib/tablegrasp:$PATH"
unset _tablegrasp_here _tablegrasp_prefix _tablegrasp_python
