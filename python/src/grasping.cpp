// tablegrasp/grasping: GraspPlanner with its robot presets, and the grasps it returns.
#include "pipeline.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/grasping/frame.hpp"
#include "tablegrasp/grasping/grasp_planner.hpp"

#include <cstring>

namespace tablegrasp::python {

namespace {

// A ranked grasp with its motion primitive, as Python sees it.
struct PyGrasp {
  grasping::GraspCandidate candidate;
  std::vector<grasping::Waypoint> waypoints;
};

struct PyObjectGrasps {
  int object_id = 0;
  std::vector<PyGrasp> ranked;  // best first
  std::string reason;
  py::dict rejected;
};

Eigen::Vector4d wxyz(const Pose& T) {
  const Quatd q(T.linear());
  return {q.w(), q.x(), q.y(), q.z()};
}

PyObjectGrasps to_python(const grasping::GraspPlanner& planner, const grasping::ObjectGrasps& plan) {
  PyObjectGrasps out;
  out.object_id = plan.object_id;
  out.reason = plan.reason;
  for (int index : plan.ranked) {
    const grasping::GraspCandidate& c = plan.candidates[std::size_t(index)];
    out.ranked.push_back({c, planner.waypoints(c)});
  }
  for (int r = 1; r < grasping::kNumRejections; ++r)
    out.rejected[grasping::rejection_name(grasping::Rejection(r))] = plan.rejections[std::size_t(r)];
  return out;
}

std::vector<PyObjectGrasps> plan_frame(grasping::GraspPlanner& planner, const grasping::Frame& frame,
                                       const py::object& object_id) {
  std::vector<grasping::ObjectGrasps> plans;
  {
    py::gil_scoped_release release;
    planner.set_frame(frame);
    if (object_id.is_none())
      plans = planner.plan_all();
    else
      plans.push_back(planner.plan_object(object_id.cast<int>()));
  }
  std::vector<PyObjectGrasps> out;
  for (const auto& p : plans) out.push_back(to_python(planner, p));
  return out;
}

grasping::RobotParams robot_from(const py::object& robot) {
  if (py::isinstance<py::str>(robot)) return grasping::RobotParams::preset(robot.cast<std::string>());
  return params_from_dict(robot, grasping::RobotParams::cosero(), "robot");
}

}  // namespace

void bind_grasping(py::module_& m) {
  py::class_<PyGrasp>(m, "Grasp",
                      "A feasible grasp: the gripper frame has x the approach, y the closing axis (base frame).")
      .def_property_readonly(
          "position", [](const PyGrasp& g) { return Vec3d(g.candidate.pose.translation()); },
          "(3,) gripper frame origin at the grasp")
      .def_property_readonly(
          "orientation_wxyz", [](const PyGrasp& g) { return wxyz(g.candidate.pose); }, "(4,)")
      .def_property_readonly(
          "pose", [](const PyGrasp& g) { return pose_matrix(g.candidate.pose); }, "4x4 at the grasp")
      .def_property_readonly("pre_grasp_position",
                             [](const PyGrasp& g) { return Vec3d(g.candidate.pre_grasp.translation()); })
      .def_property_readonly("pre_grasp_orientation_wxyz", [](const PyGrasp& g) { return wxyz(g.candidate.pre_grasp); })
      .def_property_readonly(
          "width_m", [](const PyGrasp& g) { return g.candidate.width_m; }, "object width across the fingers")
      .def_property_readonly(
          "score", [](const PyGrasp& g) { return g.candidate.score; }, "ranking score in [0, 1]")
      .def_property_readonly(
          "type", [](const PyGrasp& g) { return std::string(grasping::grasp_type_name(g.candidate.type)); },
          "'side' or 'top'")
      .def_property_readonly(
          "arm", [](const PyGrasp& g) { return std::string(grasping::arm_name(g.candidate.arm)); }, "'right' or 'left'")
      .def_property_readonly(
          "waypoints",
          [](const PyGrasp& g) {
            py::list list;
            for (const auto& w : g.waypoints) list.append(py::make_tuple(w.name, pose_matrix(w.pose)));
            return list;
          },
          "the motion primitive: list of (name, 4x4 pose)")
      .def_property_readonly(
          "waypoint_openings_m",
          [](const PyGrasp& g) {
            std::vector<double> openings;
            for (const auto& w : g.waypoints) openings.push_back(w.opening_m);
            return openings;
          },
          "the gripper opening at each waypoint")
      .def("__repr__", [](const PyGrasp& g) {
        return "Grasp(" + std::string(grasping::grasp_type_name(g.candidate.type)) + ", score " +
               std::to_string(g.candidate.score) + ")";
      });

  py::class_<PyObjectGrasps>(m, "ObjectGrasps", "The grasps planned for one object.")
      .def_readonly("object_id", &PyObjectGrasps::object_id)
      .def_property_readonly(
          "chosen",
          [](const PyObjectGrasps& o) -> py::object { return o.ranked.empty() ? py::none() : py::cast(o.ranked[0]); },
          "the best grasp, or None (see reason)")
      .def_readonly("ranked", &PyObjectGrasps::ranked, "feasible grasps, best first")
      .def_readonly("reason", &PyObjectGrasps::reason, "why there is no grasp ('' when there is one)")
      .def_readonly("rejected", &PyObjectGrasps::rejected, "candidates rejected per filter")
      .def("__repr__", [](const PyObjectGrasps& o) {
        return "ObjectGrasps(object " + std::to_string(o.object_id) + ", " + std::to_string(o.ranked.size()) +
               " grasps)";
      });

  py::class_<grasping::LabelledFrame>(m, "Frame", "A frame segmented elsewhere, for the grasp planner.")
      .def(py::init([](const py::array_t<float, py::array::c_style | py::array::forcecast>& points,
                       const py::array_t<std::uint16_t, py::array::c_style>& labels, const Vec3d& plane_normal,
                       double plane_offset, const std::optional<double>& plane_height_m) {
             if (points.ndim() != 3 || points.shape(2) != 3)
               throw InvalidArgument("points must be an HxWx3 array (base frame, NaN where no depth)");
             if (labels.ndim() != 2 || labels.shape(0) != points.shape(0) || labels.shape(1) != points.shape(1))
               throw InvalidArgument("labels must be an HxW uint16 array of the points' height and width");
             const int h = int(points.shape(0)), w = int(points.shape(1));
             std::vector<Vec3f> p(std::size_t(w) * h);
             std::memcpy(static_cast<void*>(p.data()), points.data(), p.size() * sizeof(Vec3f));  // three floats each
             std::vector<std::uint16_t> l(labels.data(), labels.data() + labels.size());
             return grasping::LabelledFrame(w, h, std::move(p), std::move(l),
                                            perception::Plane{plane_normal, plane_offset}, plane_height_m);
           }),
           py::arg("points"), py::arg("labels"), py::arg("plane_normal"), py::arg("plane_offset"),
           py::arg("plane_height_m") = py::none(),
           "points: HxWx3 float32, the organized cloud in the robot's base frame (NaN: no depth); labels: HxW\n"
           "uint16, 0 none, i > 0 the pixels of object i; the support plane normal . p + offset = 0 (normal up);\n"
           "plane_height_m: its height for the arm's torso (None: under the objects). The data is copied; each\n"
           "object's shape is described from its pixels.")
      .def_property_readonly("objects", &grasping::LabelledFrame::objects, py::return_value_policy::reference_internal,
                             "the objects described from the labels")
      .def_property_readonly("plane", &grasping::LabelledFrame::plane, py::return_value_policy::reference_internal);

  py::class_<grasping::GraspPlanner>(m, "GraspPlanner",
                                     "Side and top grasps for a parallel gripper (article section 5).")
      .def(py::init([](const py::object& robot, const py::object& params) {
             return grasping::GraspPlanner(robot_from(robot),
                                           params_from_dict(params, grasping::GraspParams{}, "params"));
           }),
           py::arg("robot") = "cosero", py::arg("params") = py::none(),
           "robot: a preset name ('cosero', 'single_arm') or a dict of the YAML files' robot section (over Cosero's\n"
           "values); params: a dict of their grasping section. Bad keys or values raise InvalidArgument.")
      .def(
          "plan",
          [](grasping::GraspPlanner& planner, const PySegmentation& r, const py::object& object_id) {
            // Every object of the primary surface, or the one asked for on its own surface.
            const int surface = object_id.is_none() ? 0 : r.result.surface_of(object_id.cast<int>());
            return plan_frame(planner, r.grasp_frame(surface), object_id);
          },
          py::arg("result"), py::arg("object_id") = py::none(),
          "Plans grasps for every object on a SegmentationResult's primary surface (or the one with object_id, on\n"
          "its surface), as a list of\n"
          "ObjectGrasps. The result's pipeline must not have segmented another frame since. Releases the GIL.")
      .def(
          "plan",
          [](grasping::GraspPlanner& planner, const grasping::LabelledFrame& frame, const py::object& object_id) {
            return plan_frame(planner, frame.view(), object_id);
          },
          py::arg("frame"), py::arg("object_id") = py::none(),
          "Plans grasps for the objects of a Frame (a segmentation made elsewhere).")
      .def_property_readonly(
          "robot", [](const grasping::GraspPlanner& g) { return g.robot().name; }, "the robot's name")
      .def(
          "params",
          [](const grasping::GraspPlanner& g) {
            grasping::GraspParams params = g.params();
            grasping::RobotParams robot = g.robot();
            return py::dict(py::arg("robot") = params_to_dict([&](ParamVisitor& v) { robot.visit(v); }),
                            py::arg("grasping") = params_to_dict([&](ParamVisitor& v) { params.visit(v); }));
          },
          "The effective robot and grasping parameters.");
}

}  // namespace tablegrasp::python
