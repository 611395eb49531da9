// tablegrasp/tracking: the multi-object tracker over segmentation results.
#include "pipeline.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/tracking/detections.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::python {

namespace {

struct PyTrack {
  tracking::Track track;
  int object = -1;  // this frame's object id, or -1
};

}  // namespace

void bind_tracking(py::module_& m) {
  py::class_<PyTrack>(m, "Track", "A tracked object (base frame of the current frame).")
      .def_property_readonly(
          "id", [](const PyTrack& t) { return t.track.id; }, "stable over the sequence")
      .def_property_readonly(
          "status", [](const PyTrack& t) { return std::string(tracking::track_status_name(t.track.status)); },
          "'tentative', 'confirmed' or 'coasting'")
      .def_property_readonly(
          "position", [](const PyTrack& t) { return t.track.position; }, "(3,) metres")
      .def_property_readonly(
          "velocity", [](const PyTrack& t) { return t.track.velocity; }, "(3,) m/s")
      .def_property_readonly(
          "extent_m", [](const PyTrack& t) { return t.track.extent_m; }, "(3,) smoothed box size")
      .def_property_readonly(
          "yaw_rad", [](const PyTrack& t) { return t.track.yaw_rad; }, "heading of the major axis")
      .def_property_readonly(
          "covariance", [](const PyTrack& t) { return t.track.covariance; }, "6x6, position and velocity")
      .def_readonly("object", &PyTrack::object, "id of this frame's object that updated it, or -1")
      .def("__repr__", [](const PyTrack& t) {
        return "Track(" + std::to_string(t.track.id) + ", " + tracking::track_status_name(t.track.status) + ")";
      });

  py::class_<tracking::Tracker>(m, "Tracker", "Kalman/Hungarian multi-object tracker with odometry compensation.")
      .def(py::init([](const py::object& params) {
             return tracking::Tracker(params_from_dict(params, tracking::TrackerParams{}, "params"));
           }),
           py::arg("params") = py::none(), "params: a dict of the YAML files' tracker section.")
      .def(
          "update",
          [](tracking::Tracker& tracker, const PySegmentation& r, const py::object& T_prev_curr, const py::object& dt_s,
             const py::object& camera) {
            std::optional<Pose> odometry;
            if (!T_prev_curr.is_none()) odometry = pose_from_array(T_prev_curr, "T_prev_curr");
            std::optional<Camera> view;
            if (!camera.is_none()) {
              view = camera.cast<Camera>();
              view->T_base_camera = r.result.T_base_camera;  // as given, or as estimated
            }
            const std::vector<tracking::Detection> detections = tracking::detections_of(r.result.objects);
            const auto& tracks = tracker.update(detections, odometry, dt_s.is_none() ? NAN : dt_s.cast<double>(),
                                                view ? &*view : nullptr);
            std::vector<PyTrack> out;
            for (const auto& t : tracks)
              out.push_back({t, t.detection >= 0 ? r.result.objects[std::size_t(t.detection)].id : -1});
            return out;
          },
          py::arg("result"), py::arg("T_prev_curr") = py::none(), py::arg("dt_s") = py::none(),
          py::arg("camera") = py::none(),
          "One frame: the result's objects, the odometry T_prev_curr (4x4: the base's motion since the previous\n"
          "frame; None: no odometry, no motion), the time since the previous frame (None: the tracker's\n"
          "frame_period_s) and the camera (tracks outside its view coast without misses; None: all in view).\n"
          "Returns every track.")
      .def("reset", &tracking::Tracker::reset, "Forgets every track.");
}

}  // namespace tablegrasp::python
