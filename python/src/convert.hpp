#pragma once
// What the binding files share: numpy conversions of poses and vectors, parameter structs from and
// to nested dicts (through the core's own visit lists and checks), and the module's sub-binders.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "tablegrasp/core/params.hpp"
#include "tablegrasp/core/types.hpp"
#include "tablegrasp/io/params_file.hpp"

namespace tablegrasp::python {

namespace py = pybind11;

// A 4x4 numpy array (checked rigid by the core) to a pose, and back.
Pose pose_from_array(const py::object& matrix, const char* what);
Eigen::Matrix4d pose_matrix(const Pose& T);

// A parameter struct from a nested dict (None: the defaults): the same keys as the YAML files;
// an unknown key or a bad value raises ValueError naming it. Then the struct's own validate().
template <class Params>
Params params_from_dict(const py::object& dict, Params params, const std::string& where) {
  if (!dict.is_none())
    load_params_dict(
        dict, [&](ParamVisitor& v) { params.visit(v); }, where);
  params.validate();
  return params;
}
void load_params_dict(const py::object& dict, const io::VisitParams& visit, const std::string& where);
// The struct's current values as a nested dict.
py::dict params_to_dict(const io::VisitParams& visit);

void bind_core(py::module_& m);
void bind_io(py::module_& m);
void bind_pipeline(py::module_& m);
void bind_grasping(py::module_& m);
void bind_tracking(py::module_& m);

}  // namespace tablegrasp::python
