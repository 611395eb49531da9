// tablegrasp/pipeline (and the perception results it returns): Pipeline, SegmentationResult,
// SupportPlane, ObjectSegment.
#include "pipeline.hpp"

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::python {

grasping::Frame PySegmentation::grasp_frame(int surface) const {
  if (!pipeline || pipeline->frames != frame)
    throw InvalidArgument(
        "this result's pipeline has segmented another frame since: plan grasps before the next segment() call "
        "(or use one Pipeline per frame in flight)");
  return pipeline->pipeline.grasp_frame(surface);
}

namespace {

// A read-only numpy view of `data` (rows x cols x channels) kept alive by `owner`.
template <class T>
py::array_t<T> view(const T* data, py::ssize_t rows, py::ssize_t cols, py::ssize_t channels, py::handle owner) {
  std::vector<py::ssize_t> shape{rows, cols},
      strides{cols * channels * py::ssize_t(sizeof(T)), channels * py::ssize_t(sizeof(T))};
  if (channels > 1) shape.push_back(channels), strides.push_back(sizeof(T));
  py::array_t<T> a(shape, strides, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// The depth array as a DepthImage over the same memory (no copy).
DepthImage depth_view(const py::array& depth, const Camera& camera) {
  if (depth.ndim() != 2)
    throw InvalidArgument("depth must be a 2-D array (height x width), got " + std::to_string(depth.ndim()) +
                          " dimensions");
  if (!(depth.flags() & py::array::c_style))
    throw InvalidArgument("depth must be C-contiguous (np.ascontiguousarray(depth))");
  const int h = int(depth.shape(0)), w = int(depth.shape(1));
  if (depth.dtype().is(py::dtype::of<std::uint16_t>()))
    return DepthImage::view_uint16(
        w, h, View<std::uint16_t>(static_cast<const std::uint16_t*>(depth.data()), depth.size()), camera.depth_scale_m);
  if (depth.dtype().is(py::dtype::of<float>()))
    return DepthImage::view_float(w, h, View<float>(static_cast<const float*>(depth.data()), depth.size()));
  throw InvalidArgument("depth must be uint16 (units of depth_scale_m) or float32 (metres), got " +
                        py::str(depth.dtype()).cast<std::string>());
}

py::array_t<double> hull_points(const perception::SupportPlane& p) {
  py::array_t<double> hull({py::ssize_t(p.hull.size()), py::ssize_t(3)});
  auto h = hull.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.hull.size(); ++i) {
    h(i, 0) = p.hull[i].x(), h(i, 1) = p.hull[i].y(), h(i, 2) = p.plane.height_at(p.hull[i]);
  }
  return hull;
}

py::array_t<std::int32_t> pixel_rows_cols(const perception::ObjectSegment& o, int width) {
  py::array_t<std::int32_t> rc({py::ssize_t(o.pixels.size()), py::ssize_t(2)});
  auto a = rc.mutable_unchecked<2>();
  for (std::size_t i = 0; i < o.pixels.size(); ++i) a(i, 0) = o.pixels[i] / width, a(i, 1) = o.pixels[i] % width;
  return rc;
}

}  // namespace

void bind_pipeline(py::module_& m) {
  py::class_<perception::SupportPlane>(m, "SupportPlane", "The support surface (base frame, normal up).")
      .def_readonly("found", &perception::SupportPlane::found, "False when there is no table in view (see reason)")
      .def_readonly("reason", &perception::SupportPlane::reason, "why no plane was found")
      .def_property_readonly(
          "normal", [](const perception::SupportPlane& p) { return p.plane.normal; },
          "(3,) unit normal, up; the plane is normal . p + offset = 0")
      .def_property_readonly(
          "offset", [](const perception::SupportPlane& p) { return p.plane.offset; }, "metres")
      .def_readonly("height_m", &perception::SupportPlane::height_m, "height of the plane under its hull's centre")
      .def_property_readonly("hull", &hull_points, "(K, 3) convex hull on the plane, counter-clockwise")
      .def_property_readonly(
          "hull_edge_open",
          [](const perception::SupportPlane& p) {
            return std::vector<bool>(p.hull_edge_open.begin(), p.hull_edge_open.end());
          },
          "per hull edge i (hull[i] to hull[i+1]): the surface may go on beyond it, unseen")
      .def_readonly("num_inliers", &perception::SupportPlane::num_inliers, "points on the plane");

  py::class_<perception::ObjectSegment>(m, "ObjectSegment", "An object standing on the support plane.",
                                        py::dynamic_attr())
      .def_readonly("id", &perception::ObjectSegment::id, "1..N, its value in the label image")
      .def_readonly("surface", &perception::ObjectSegment::surface,
                    "the support surface it stands on: an index into SegmentationResult.planes")
      .def_readonly("centroid", &perception::ObjectSegment::centroid, "(3,) mean of its points, base frame")
      .def_property_readonly(
          "box_pose", [](const perception::ObjectSegment& o) { return pose_matrix(o.box_pose); },
          "4x4 box centre pose: x major axis, y minor axis, z the plane normal")
      .def_readonly("extent_m", &perception::ObjectSegment::extent_m, "(3,) box size along major, minor, up")
      .def_readonly("height_m", &perception::ObjectSegment::height_m, "top above the plane")
      .def_readonly("base_m", &perception::ObjectSegment::base_m,
                    "bottom above the plane: 0, or the top of the object it stands on (the box spans base to top)")
      .def_readonly("major_axis", &perception::ObjectSegment::major_axis, "(3,)")
      .def_readonly("minor_axis", &perception::ObjectSegment::minor_axis, "(3,)")
      .def_property_readonly("num_points", [](const perception::ObjectSegment& o) { return o.pixels.size(); })
      .def_property_readonly(
          "pixel_indices", [](const perception::ObjectSegment& o) { return o.pixels; }, "row-major pixel indices")
      .def("__repr__", [](const perception::ObjectSegment& o) {
        return "ObjectSegment(id=" + std::to_string(o.id) + ", " + std::to_string(o.pixels.size()) + " points)";
      });

  py::class_<PySegmentation>(m, "SegmentationResult", "One frame's plane, objects and labels (a copy; yours to keep).")
      .def_property_readonly(
          "plane", [](const PySegmentation& s) { return &s.result.plane; }, py::return_value_policy::reference_internal)
      .def_property_readonly(
          "planes",
          [](py::object self) {
            py::list list;
            for (const auto& p : self.cast<const PySegmentation&>().result.planes)
              list.append(py::cast(&p, py::return_value_policy::reference_internal, self));
            return list;
          },
          "every support surface found, the primary first (support_plane.max_surfaces > 1 for more)")
      .def_property_readonly(
          "objects",
          [](py::object self) {
            const auto& s = self.cast<const PySegmentation&>();
            py::list list;
            for (const auto& o : s.result.objects) {
              py::object object = py::cast(&o, py::return_value_policy::reference_internal, self);
              object.attr("pixels") = pixel_rows_cols(o, s.result.width);  // (N, 2) row, column
              list.append(object);
            }
            return list;
          },
          "the objects, ids 1..N; each with .pixels, (N, 2) row and column of its pixels")
      .def(
          "pixels",
          [](const PySegmentation& s, int object_id) {
            for (const auto& o : s.result.objects)
              if (o.id == object_id) return pixel_rows_cols(o, s.result.width);
            throw InvalidArgument("no object " + std::to_string(object_id) + " in this result");
          },
          py::arg("object_id"), "(N, 2) row, column of the object's pixels")
      .def_property_readonly(
          "rejected",
          [](const PySegmentation& s) {
            py::list list;
            for (const auto& r : s.result.rejected)
              list.append(py::dict(py::arg("reason") = r.reason, py::arg("num_points") = r.num_points,
                                   py::arg("centroid") = r.centroid));
            return list;
          },
          "structures that are no objects (walls, cupboards), each a dict: reason, num_points, centroid (3,)")
      .def_property_readonly(
          "labels",
          [](py::object self) {
            const auto& s = self.cast<const PySegmentation&>();
            return view(s.result.labels.data(), s.result.height, s.result.width, 1, self);
          },
          "HxW uint16 label image: 0 none, i object i (a read-only view)")
      .def_property_readonly(
          "plane_mask",
          [](py::object self) {
            const auto& s = self.cast<const PySegmentation&>();
            return view(s.result.plane_mask.data(), s.result.height, s.result.width, 1, self);
          },
          "HxW uint8: 0 off the support plane, 1 on it, 2 on it with a horizontal normal (a read-only view)")
      .def_property_readonly(
          "T_base_camera", [](const PySegmentation& s) { return pose_matrix(s.result.T_base_camera); },
          "4x4 camera pose used: as given, or estimated")
      .def_property_readonly(
          "pose_estimated", [](const PySegmentation& s) { return s.result.pose_estimated; },
          "True when the camera pose was estimated from the scene")
      .def_property_readonly("pose_reason", [](const PySegmentation& s) { return s.result.pose_reason; })
      .def_readonly("depth_address", &PySegmentation::depth_address,
                    "address of the depth pixels segment() read: the input array's own (depth.ctypes.data), not a copy")
      .def_property_readonly("width", [](const PySegmentation& s) { return s.result.width; })
      .def_property_readonly("height", [](const PySegmentation& s) { return s.result.height; })
      .def_property_readonly(
          "num_valid", [](const PySegmentation& s) { return s.result.num_valid; }, "valid depth pixels")
      .def_property_readonly(
          "timing_ms",
          [](const PySegmentation& s) {
            const StageTimings& t = s.result.timing;
            return py::dict(py::arg("cloud") = t.cloud_ms, py::arg("normals") = t.normals_ms,
                            py::arg("pose") = t.pose_ms, py::arg("plane") = t.plane_ms,
                            py::arg("objects") = t.objects_ms, py::arg("total") = t.total_ms);
          },
          "milliseconds per stage")
      .def("__repr__", [](const PySegmentation& s) {
        return "SegmentationResult(plane " + std::string(s.result.plane.found ? "found" : "not found") + ", " +
               std::to_string(s.result.objects.size()) + " objects)";
      });

  py::class_<PyPipeline, std::shared_ptr<PyPipeline>>(
      m, "Pipeline", "Segments depth frames: support plane, objects, labels. Keep one: it reuses its buffers.")
      .def(py::init([](const py::object& params) {
             return std::make_shared<PyPipeline>(params_from_dict(params, PipelineParams{}, "params"));
           }),
           py::arg("params") = py::none(),
           "params: a nested dict with the keys of the YAML files' pipeline sections (normals, support_plane,\n"
           "objects, max_up_angle_deg, pipeline: {threads}); missing keys keep the defaults; an unknown key or\n"
           "a bad value raises InvalidArgument (a ValueError) naming it.")
      .def(
          "segment",
          [](const std::shared_ptr<PyPipeline>& self, const py::array& depth, const Camera& camera) {
            const DepthImage image = depth_view(depth, camera);
            auto out = std::make_unique<PySegmentation>();
            {
              py::gil_scoped_release release;
              out->result = self->pipeline.segment(image, camera);
            }
            out->pipeline = self;
            out->depth_address = image.encoding() == DepthEncoding::kUint16 ? std::uintptr_t(image.uint16_data().data())
                                                                            : std::uintptr_t(image.float_data().data());
            out->frame = ++self->frames;
            return out;
          },
          py::arg("depth"), py::arg("camera"),
          "Segments one frame. depth: HxW uint16 (units of camera.depth_scale_m) or float32 (metres; 0 or NaN\n"
          "invalid), C-contiguous, the camera's size; read in place, not copied. Without camera.T_base_camera\n"
          "the pose is estimated from the scene. Releases the GIL. Raises InvalidArgument for a wrong dtype,\n"
          "layout or size, or implausible depth values. No table in view is a result (plane.found False).")
      .def(
          "cloud",
          [](py::object self) {
            const OrganizedCloud& c = self.cast<const PyPipeline&>().pipeline.cloud();
            return view(c.points.empty() ? nullptr : c.points.front().data(), c.height, c.width, 3, self);
          },
          "The last frame's organized cloud, HxWx3 float32, base frame, NaN where no depth: a read-only view,\n"
          "overwritten by the next segment() call.")
      .def(
          "params",
          [](const PyPipeline& p) {
            PipelineParams params = p.pipeline.params();
            return params_to_dict([&](ParamVisitor& v) { params.visit(v); });
          },
          "The effective parameters as a nested dict.");

  m.def(
      "default_params",
      [] {
        PipelineParams params;
        return params_to_dict([&](ParamVisitor& v) { params.visit(v); });
      },
      "The pipeline's default parameters (the article's values) as a nested dict.");
}

}  // namespace tablegrasp::python
