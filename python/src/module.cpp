// The `tablegrasp` Python module: the pipeline, the grasp planner and the tracker over numpy arrays.
#include "convert.hpp"
#include "tablegrasp/core/errors.hpp"

PYBIND11_MODULE(tablegrasp, m) {
  namespace py = pybind11;
  m.doc() =
      "tablegrasp: support surfaces, objects and parallel-gripper grasps from depth images.\n\n"
      "    camera = tablegrasp.Camera.from_file('frame_camera.json')\n"
      "    depth = tablegrasp.read_depth_png('frame_depth.png')\n"
      "    r = tablegrasp.Pipeline().segment(depth, camera)\n"
      "    plans = tablegrasp.GraspPlanner().plan(r)\n";
  m.attr("__version__") = "0.2.0";
  // Translators registered last are tried first: the base class first.
  py::register_exception<tablegrasp::Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<tablegrasp::InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);
  py::register_exception<tablegrasp::IoError>(m, "IoError", PyExc_OSError);
  m.attr("Error").attr("__doc__") = "Base of tablegrasp's errors.";
  m.attr("InvalidArgument").attr("__doc__") = "Bad input data or parameters (a ValueError).";
  m.attr("IoError").attr("__doc__") = "A file that cannot be read or written, or is malformed (an OSError).";
  tablegrasp::python::bind_core(m);
  tablegrasp::python::bind_io(m);
  tablegrasp::python::bind_pipeline(m);
  tablegrasp::python::bind_grasping(m);
  tablegrasp::python::bind_tracking(m);
}
