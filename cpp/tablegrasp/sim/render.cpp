#include "tablegrasp/sim/render.hpp"
#include "tablegrasp/core/math.hpp"

#include <cmath>
#include <random>

#include "tablegrasp/core/errors.hpp"

namespace tablegrasp::sim {

void SensorParams::visit(ParamVisitor& v) {
  v.field("noise_free", noise_free, "exact geometry: no noise, quantization, dropouts, shadows or grazing loss");
  v.field("min_range_m", min_range_m, "nearer depth is invalid");
  v.field("max_range_m", max_range_m, "farther depth is invalid");
  v.field("noise_base_m", noise_base_m, "axial noise sigma(z) = base + quadratic * (z - offset)^2");
  v.field("noise_quadratic_per_m", noise_quadratic_per_m, "quadratic term of the axial noise");
  v.field("noise_offset_m", noise_offset_m, "offset of the axial noise model");
  v.field("baseline_m", baseline_m, "projector to camera distance; casts the shadow band at depth edges");
  v.field("disparity_focal_px", disparity_focal_px, "focal length at which disparity is quantized");
  v.field("disparity_subpixel", disparity_subpixel, "disparity quantization steps per pixel");
  v.field("dropout_fraction", dropout_fraction, "share of pixels lost at random");
  v.field("grazing_start_deg", grazing_start_deg, "incidence angle where pixels start to drop out");
  v.field("grazing_end_deg", grazing_end_deg, "incidence angle beyond which all pixels are lost");
}

void SensorParams::validate() const {
  check::positive("sensor.min_range_m", min_range_m);
  check::less("sensor.min_range_m", min_range_m, "sensor.max_range_m", max_range_m);
  check::non_negative("sensor.noise_base_m", noise_base_m);
  check::non_negative("sensor.noise_quadratic_per_m", noise_quadratic_per_m);
  check::finite("sensor.noise_offset_m", noise_offset_m);
  check::non_negative("sensor.baseline_m", baseline_m);
  check::positive("sensor.disparity_focal_px", disparity_focal_px);
  if (disparity_subpixel < 1) check::fail("sensor.disparity_subpixel", disparity_subpixel, "must be >= 1");
  check::in_range("sensor.dropout_fraction", dropout_fraction, 0.0, 1.0);
  check::in_range("sensor.grazing_start_deg", grazing_start_deg, 0.0, 90.0);
  check::in_range("sensor.grazing_end_deg", grazing_end_deg, 0.0, 90.0);
  check::less("sensor.grazing_start_deg", grazing_start_deg, "sensor.grazing_end_deg", grazing_end_deg);
}

namespace {

struct Hit {
  double t = 0.0;
  Vec3d normal = Vec3d::Zero();
  const Shape* shape = nullptr;
};

class Caster {
 public:
  explicit Caster(const Scene& scene) {
    for (const auto& s : scene.environment) shapes_.push_back(&s);
    for (const auto& o : scene.objects)
      for (const auto& s : o.parts) shapes_.push_back(&s);
  }
  bool nearest(const Vec3d& origin, const Vec3d& direction, Hit& hit) const {
    hit.t = 1e300;
    hit.shape = nullptr;
    double t;
    Vec3d n;
    for (const Shape* s : shapes_)
      if (s->intersect(origin, direction, 1e-9, hit.t, t, n)) {
        hit.t = t;
        hit.normal = n;
        hit.shape = s;
      }
    return hit.shape != nullptr;
  }
  bool blocked(const Vec3d& from, const Vec3d& to) const {
    const Vec3d direction = to - from;
    double t;
    Vec3d n;
    for (const Shape* s : shapes_)
      if (s->intersect(from, direction, 1e-6, 1.0 - 1e-5, t, n)) return true;
    return false;
  }

 private:
  std::vector<const Shape*> shapes_;
};

}  // namespace

Rendering render(Scene& scene, const SensorParams& sensor, std::uint64_t noise_seed) {
  sensor.validate();
  scene.camera.validate();
  if (!scene.camera.T_base_camera) throw InvalidArgument("render: the scene's camera has no pose");
  const CameraIntrinsics& k = scene.camera.intrinsics;
  const Pose& T = *scene.camera.T_base_camera;
  const Mat3d R = T.linear();
  const Vec3d eye = T.translation();
  const Vec3d projector = eye + R.col(0) * sensor.baseline_m;
  const double scale = scene.camera.depth_scale_m;
  const double cos_start = std::cos(deg_to_rad(sensor.grazing_start_deg));
  const double cos_end = std::cos(deg_to_rad(sensor.grazing_end_deg));
  const double disparity_per_inv_depth = sensor.baseline_m * sensor.disparity_focal_px * sensor.disparity_subpixel;

  std::mt19937_64 rng(noise_seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> gaussian(0.0, 1.0);

  const Caster caster(scene);
  const int n = k.width * k.height;
  std::vector<std::uint16_t> depth(n, 0);
  Rendering out;
  out.labels.assign(n, kLabelBackground);
  for (auto& o : scene.objects) o.num_pixels = o.num_valid_pixels = 0;

  Hit hit;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const int i = v * k.width + u;
      // Camera-z component 1, so the ray parameter t is the depth.
      const Vec3d direction = R * Vec3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      if (!caster.nearest(eye, direction, hit)) continue;
      std::uint16_t label = hit.shape->label;
      if (label == kLabelSupport && hit.normal.z() < 0.9) label = kLabelBackground;  // edges of the board
      out.labels[i] = label;

      double z = hit.t;
      bool valid = z >= sensor.min_range_m && z <= sensor.max_range_m;
      if (valid && !sensor.noise_free) {
        const double cos_incidence = -hit.normal.dot(direction.normalized());
        const double p_grazing = std::clamp((cos_start - cos_incidence) / (cos_start - cos_end), 0.0, 1.0);
        const double draw_grazing = uniform(rng), draw_dropout = uniform(rng), draw_noise = gaussian(rng);
        if (draw_grazing < p_grazing || draw_dropout < sensor.dropout_fraction) valid = false;
        if (valid && sensor.baseline_m > 0.0 && caster.blocked(eye + z * direction, projector)) valid = false;
        if (valid) {
          const double dz = z - sensor.noise_offset_m;
          z += draw_noise * (sensor.noise_base_m + sensor.noise_quadratic_per_m * dz * dz);
          const double disparity = std::round(disparity_per_inv_depth / z);
          z = disparity > 0 ? disparity_per_inv_depth / disparity : 0.0;
          valid = z >= sensor.min_range_m && z <= sensor.max_range_m;
        }
      }
      const long units = std::lround(z / scale);
      if (valid && units > 0 && units < 65536) depth[i] = std::uint16_t(units);
      if (label >= kFirstObjectLabel) {
        ObjectTruth& object = scene.objects[label - kFirstObjectLabel];
        ++object.num_pixels;
        object.num_valid_pixels += depth[i] != 0;
      }
    }
  }
  out.depth = DepthImage::from_uint16(k.width, k.height, std::move(depth), scale);
  return out;
}

}  // namespace tablegrasp::sim
