#include "convert.hpp"

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::python {

Pose pose_from_array(const py::object& matrix, const char* what) {
  const py::array_t<double> a = py::array_t<double, py::array::forcecast>::ensure(matrix);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw InvalidArgument(std::string(what) + " must be a 4x4 array");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = a.at(r, c);
  return pose_from_matrix(M, what);
}

Eigen::Matrix4d pose_matrix(const Pose& T) { return T.matrix(); }

void load_params_dict(const py::object& dict, const io::VisitParams& visit, const std::string& where) {
  if (!py::isinstance<py::dict>(dict)) throw InvalidArgument(where + ": parameters must be a dict (or None)");
  const std::string text = py::module_::import("json").attr("dumps")(dict).cast<std::string>();
  try {
    io::load_params_text(text, false, visit, where);
  } catch (const IoError& e) {  // an unknown key or a value of the wrong type: bad input, not a file
    throw InvalidArgument(e.what());
  }
}

py::dict params_to_dict(const io::VisitParams& visit) {
  return py::module_::import("json").attr("loads")(io::params_to_json(visit));
}

}  // namespace tablegrasp::python
