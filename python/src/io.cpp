// tablegrasp/io: depth PNGs.
#include "convert.hpp"
#include "tablegrasp/io/png.hpp"

namespace tablegrasp::python {

void bind_io(py::module_& m) {
  m.def(
      "read_depth_png",
      [](const std::string& path) {
        auto image = std::make_unique<Image16>(io::read_png_gray16(path));
        const py::ssize_t h = image->height, w = image->width;
        std::uint16_t* data = image->data.data();
        py::capsule owner(image.release(), [](void* p) { delete static_cast<Image16*>(p); });
        return py::array_t<std::uint16_t>(
            {h, w}, {w * py::ssize_t(sizeof(std::uint16_t)), py::ssize_t(sizeof(std::uint16_t))}, data, owner);
      },
      py::arg("path"),
      "Reads a single-channel 16-bit depth PNG as an HxW uint16 array (units of the camera's depth_scale_m).\n"
      "Raises IoError (an OSError) for a missing, truncated or non-16-bit file.");
}

}  // namespace tablegrasp::python
