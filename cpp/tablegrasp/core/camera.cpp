#include "tablegrasp/core/camera.hpp"

#include <cmath>
#include <string>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/params.hpp"

namespace tablegrasp {

void CameraIntrinsics::validate() const {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("camera size " + std::to_string(width) + "x" + std::to_string(height) + " must be positive");
  check::positive("camera.fx", fx);
  check::positive("camera.fy", fy);
  check::finite("camera.cx", cx);
  check::finite("camera.cy", cy);
}

void Camera::validate() const {
  intrinsics.validate();
  check::positive("camera.depth_scale_m", depth_scale_m);
  if (T_base_camera) check_rigid(*T_base_camera, "camera.T_base_camera");
}

}  // namespace tablegrasp
