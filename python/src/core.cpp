// tablegrasp/core: the camera.
#include "convert.hpp"
#include "tablegrasp/core/camera.hpp"
#include "tablegrasp/io/camera_file.hpp"

namespace tablegrasp::python {

void bind_core(py::module_& m) {
  py::class_<Camera>(m, "Camera", "Pinhole depth camera: intrinsics, depth scale and (optionally) its pose.")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy, double depth_scale_m,
                       const py::object& T_base_camera) {
             Camera c;
             c.intrinsics = {width, height, fx, fy, cx, cy};
             c.depth_scale_m = depth_scale_m;
             if (!T_base_camera.is_none()) c.T_base_camera = pose_from_array(T_base_camera, "T_base_camera");
             c.validate();
             return c;
           }),
           py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           py::arg("depth_scale_m") = Camera{}.depth_scale_m, py::arg("T_base_camera") = py::none(),
           "A camera of width x height pixels, focal lengths and principal point in pixels, metres per unit of\n"
           "a uint16 depth image, and T_base_camera (4x4: camera optical frame to robot base; None: unknown,\n"
           "estimated from the scene). Raises InvalidArgument (a ValueError) for a bad value.")
      .def_static("from_file", &io::read_camera_file, py::arg("path"),
                  "Reads a camera JSON file, or a ROS camera_info YAML (.yaml/.yml), as the CLI does.")
      .def_property_readonly(
          "width", [](const Camera& c) { return c.intrinsics.width; }, "pixels")
      .def_property_readonly(
          "height", [](const Camera& c) { return c.intrinsics.height; }, "pixels")
      .def_property_readonly(
          "fx", [](const Camera& c) { return c.intrinsics.fx; }, "focal length, pixels")
      .def_property_readonly(
          "fy", [](const Camera& c) { return c.intrinsics.fy; }, "focal length, pixels")
      .def_property_readonly(
          "cx", [](const Camera& c) { return c.intrinsics.cx; }, "principal point, pixels")
      .def_property_readonly(
          "cy", [](const Camera& c) { return c.intrinsics.cy; }, "principal point, pixels")
      .def_readonly("depth_scale_m", &Camera::depth_scale_m, "metres per unit of a uint16 depth image")
      .def_property_readonly(
          "T_base_camera",
          [](const Camera& c) -> py::object {
            return c.T_base_camera ? py::cast(pose_matrix(*c.T_base_camera)) : py::none();
          },
          "4x4 pose of the camera in the robot's base frame, or None when unknown")
      .def("__repr__", [](const Camera& c) {
        return "Camera(" + std::to_string(c.intrinsics.width) + "x" + std::to_string(c.intrinsics.height) +
               ", fx=" + std::to_string(c.intrinsics.fx) + (c.T_base_camera ? ", posed)" : ", pose unknown)");
      });
}

}  // namespace tablegrasp::python
