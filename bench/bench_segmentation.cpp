// Segmentation benchmarks: each stage and the whole frame, on generated tabletop frames with five
// objects at 640x480 and 160x120; with TABLEGRASP_WITH_PCL, the same stages done with PCL 1.13 on
// the same frames. Run: build/bench/tablegrasp_bench --benchmark_repetitions=10
//   --benchmark_report_aggregates_only=true   (docs/benchmarks.md)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include "median.hpp"
#include "tablegrasp/core/math.hpp"
#include "tablegrasp/io/pcd.hpp"
#include "tablegrasp/pipeline/pipeline.hpp"
#include "tablegrasp/sim/generator.hpp"
#include "tablegrasp/sim/render.hpp"

#ifdef TABLEGRASP_WITH_PCL
#include <pcl/features/integral_image_normal.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/euclidean_cluster_comparator.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>
#endif

namespace tablegrasp {
namespace {

using bench::median;

struct BenchFrame {
  DepthImage depth;
  Camera camera;
};

// A generated tabletop frame with exactly five objects, the same on every run.
const BenchFrame& frame(int width) {
  static std::map<int, BenchFrame> frames;  // benchmark fixtures only; the library has no statics
  auto it = frames.find(width);
  if (it != frames.end()) return it->second;
  sim::SceneParams params;
  params.image_width_px = width;
  params.image_height_px = width * 3 / 4;
  for (std::uint64_t seed = 1;; ++seed) {
    sim::Scene scene = sim::generate_scene(sim::Family::kTabletop, seed, 0, params);
    if (scene.objects.size() != 5) continue;
    sim::Rendering r = sim::render(scene, sim::SensorParams{}, seed);
    return frames[width] = BenchFrame{std::move(r.depth), scene.camera};
  }
}

// PCL's stereo cloud of a mug on a table (a real frame, 640x480, camera frame: pose unknown), from
// the shared data when present (TABLEGRASP_MUG_PCD overrides the path).
// Its focal length estimated from the points, as `tablegrasp segment --pcd` does.
struct MugCloud {
  OrganizedCloud cloud;
  double focal_px = 0.0;
};
const MugCloud* mug_cloud() {
  static MugCloud mug;
  static bool loaded = false;
  if (loaded) return mug.cloud.size() ? &mug : nullptr;
  loaded = true;
  const char* env = std::getenv("TABLEGRASP_MUG_PCD");
  const std::string path = env ? env : TABLEGRASP_MUG_PCD;
  if (!std::ifstream(path)) return nullptr;
  const io::PcdCloud pcd = io::read_pcd(path);
  mug.cloud = io::to_organized_cloud(pcd);
  mug.focal_px = io::estimate_intrinsics(pcd).fx;
  return &mug;
}

void BM_Pipeline(benchmark::State& state) {
  const BenchFrame& f = frame(int(state.range(0)));
  Pipeline pipeline;
  std::size_t objects = 0;
  for (auto _ : state) objects = pipeline.segment(f.depth, f.camera).objects.size();
  state.counters["objects"] = double(objects);
}
BENCHMARK(BM_Pipeline)->Arg(640)->Arg(160)->Unit(benchmark::kMillisecond);

void BM_BackProject(benchmark::State& state) {
  const BenchFrame& f = frame(int(state.range(0)));
  OrganizedCloud cloud;
  for (auto _ : state) back_project(f.depth, f.camera.intrinsics, *f.camera.T_base_camera, cloud);
}
BENCHMARK(BM_BackProject)->Arg(640)->Arg(160)->Unit(benchmark::kMillisecond);

void BM_Normals(benchmark::State& state) {
  const BenchFrame& f = frame(int(state.range(0)));
  OrganizedCloud cloud;
  back_project(f.depth, f.camera.intrinsics, *f.camera.T_base_camera, cloud);
  perception::NormalParams params;
  params.stride_px = int(state.range(1));
  perception::NormalEstimator estimator(params);
  std::vector<std::uint8_t> facing;  // as the pipeline runs it: the normals stay on their grid
  for (auto _ : state) estimator.compute(cloud, Vec3f::UnitZ(), 0.94f, facing, f.camera.intrinsics.fx);
}
BENCHMARK(BM_Normals)->Args({640, 0})->Args({640, 1})->Args({160, 0})->Unit(benchmark::kMillisecond);

// The per-stage figures as the pipeline measures them inside one run, medians over iterations.
// BM_Stages runs on one thread, BM_StagesThreads on the second argument's number of threads.
void run_stages(benchmark::State& state, int threads) {
  const BenchFrame& f = frame(int(state.range(0)));
  PipelineParams params;
  params.threads = threads;
  Pipeline pipeline(params);
  std::vector<double> cloud, normals, plane, objects;
  for (auto _ : state) {
    const StageTimings& t = pipeline.segment(f.depth, f.camera).timing;
    cloud.push_back(t.cloud_ms), normals.push_back(t.normals_ms), plane.push_back(t.plane_ms),
        objects.push_back(t.objects_ms);
  }
  state.counters["cloud_ms"] = median(cloud);
  state.counters["normals_ms"] = median(normals);
  state.counters["plane_ms"] = median(plane);
  state.counters["objects_ms"] = median(objects);
}
void BM_Stages(benchmark::State& state) { run_stages(state, 1); }
BENCHMARK(BM_Stages)->Arg(640)->Arg(160)->Unit(benchmark::kMillisecond);
void BM_StagesThreads(benchmark::State& state) { run_stages(state, int(state.range(1))); }
BENCHMARK(BM_StagesThreads)->Args({640, 2})->Args({160, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// The mug cloud, pose unknown, on range(0) threads, with the stage split.
void BM_MugStages(benchmark::State& state) {
  const MugCloud* mug = mug_cloud();
  if (!mug) {
    state.SkipWithError("the mug cloud is not there (../shared/data/real or TABLEGRASP_MUG_PCD)");
    return;
  }
  PipelineParams params;
  params.threads = int(state.range(0));
  Pipeline pipeline(params);
  std::vector<double> cloud, normals, pose, plane, objects;
  std::size_t found = 0;
  for (auto _ : state) {
    const SegmentationResult& r = pipeline.segment_cloud(mug->cloud, std::nullopt, mug->focal_px);
    const StageTimings& t = r.timing;
    cloud.push_back(t.cloud_ms), normals.push_back(t.normals_ms), pose.push_back(t.pose_ms),
        plane.push_back(t.plane_ms), objects.push_back(t.objects_ms);
    found = r.objects.size();
  }
  state.counters["cloud_ms"] = median(cloud);
  state.counters["normals_ms"] = median(normals);
  state.counters["pose_ms"] = median(pose);
  state.counters["plane_ms"] = median(plane);
  state.counters["objects_ms"] = median(objects);
  state.counters["objects"] = double(found);
}
BENCHMARK(BM_MugStages)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef TABLEGRASP_WITH_PCL
// The same stages with PCL: integral-image normals, horizontal points, RANSAC plane, convex hull,
// polygonal prism, then Euclidean (kd-tree) or organized connected-component clustering.
struct PclStages {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  // Horizontal points: the normal within this of `up`; and, with a known pose, 0.2-1 m high.
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  float min_cos = float(std::cos(deg_to_rad(20.0)));
  bool height_limits = true;

  explicit PclStages(const BenchFrame& f) {
    OrganizedCloud organized;
    back_project(f.depth, f.camera.intrinsics, *f.camera.T_base_camera, organized);
    assign(organized);
  }
  // A cloud in the camera frame, pose unknown: the plane facing the image's up (as the pipeline's
  // pose estimate), no height limits.
  explicit PclStages(const OrganizedCloud& in_camera)
      : up(-Eigen::Vector3f::UnitY()), min_cos(float(std::cos(deg_to_rad(60.0)))), height_limits(false) {
    assign(in_camera);
  }
  void assign(const OrganizedCloud& organized) {
    cloud->width = organized.width;
    cloud->height = organized.height;
    cloud->is_dense = false;
    cloud->resize(std::size_t(organized.size()));
    for (int i = 0; i < organized.size(); ++i) {
      const Vec3f& p = organized.points[i];
      (*cloud)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
    }
    cloud->sensor_origin_ = Eigen::Vector4f(float(organized.viewpoint.x()), float(organized.viewpoint.y()),
                                            float(organized.viewpoint.z()), 1.0f);
  }

  // Everything up to the object candidates; returns them.
  pcl::PointIndices::Ptr candidates() {
    pcl::PointCloud<pcl::Normal> normals;
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.AVERAGE_3D_GRADIENT);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(10.0f);
    ne.setViewPoint(cloud->sensor_origin_.x(), cloud->sensor_origin_.y(), cloud->sensor_origin_.z());
    ne.setInputCloud(cloud);
    ne.compute(normals);
    pcl::PointIndices::Ptr horizontal(new pcl::PointIndices);
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const auto& n = normals[i];
      const auto& p = (*cloud)[i];
      const float facing = std::abs(n.normal_x * up.x() + n.normal_y * up.y() + n.normal_z * up.z());
      if (std::isfinite(facing) && facing >= min_cos && (!height_limits || (p.z >= 0.2f && p.z <= 1.0f)))
        horizontal->indices.push_back(int(i));
    }
    pcl::SACSegmentation<pcl::PointXYZ> sac;
    sac.setOptimizeCoefficients(true);
    sac.setModelType(pcl::SACMODEL_PLANE);
    sac.setMethodType(pcl::SAC_RANSAC);
    sac.setDistanceThreshold(0.012);
    sac.setMaxIterations(50);
    sac.setInputCloud(cloud);
    sac.setIndices(horizontal);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients::Ptr coefficients(new pcl::ModelCoefficients);
    sac.segment(*inliers, *coefficients);
    pcl::PointCloud<pcl::PointXYZ>::Ptr projected(new pcl::PointCloud<pcl::PointXYZ>),
        hull(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::ProjectInliers<pcl::PointXYZ> project;
    project.setModelType(pcl::SACMODEL_PLANE);
    project.setInputCloud(cloud);
    project.setIndices(inliers);
    project.setModelCoefficients(coefficients);
    project.filter(*projected);
    pcl::ConvexHull<pcl::PointXYZ> chull;
    chull.setDimension(2);
    chull.setInputCloud(projected);
    chull.reconstruct(*hull);
    pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
    prism.setInputCloud(cloud);
    prism.setInputPlanarHull(hull);
    prism.setHeightLimits(0.006, 0.6);
    prism.setViewPoint(cloud->sensor_origin_.x(), cloud->sensor_origin_.y(),
                       cloud->sensor_origin_.z());  // "above" faces the camera
    pcl::PointIndices::Ptr objects(new pcl::PointIndices);
    prism.segment(*objects);
    return objects;
  }
};

void BM_PclEuclidean(benchmark::State& state) {
  PclStages pcl_stages(frame(int(state.range(0))));
  std::size_t clusters = 0;
  for (auto _ : state) {
    const pcl::PointIndices::Ptr objects = pcl_stages.candidates();
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.012);
    ec.setMinClusterSize(12);
    ec.setSearchMethod(tree);
    ec.setInputCloud(pcl_stages.cloud);
    ec.setIndices(objects);
    std::vector<pcl::PointIndices> found;
    ec.extract(found);
    clusters = found.size();
  }
  state.counters["objects"] = double(clusters);
}
BENCHMARK(BM_PclEuclidean)->Arg(640)->Arg(160)->Unit(benchmark::kMillisecond);

// Organized connected components on PCL's candidates: PCL's fastest chain.
std::size_t pcl_organized_clusters(PclStages& pcl_stages) {
  const pcl::PointIndices::Ptr objects = pcl_stages.candidates();
  pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
  labels->width = pcl_stages.cloud->width;
  labels->height = pcl_stages.cloud->height;
  labels->resize(pcl_stages.cloud->size());
  for (auto& l : *labels) l.label = 1;
  for (int i : objects->indices) (*labels)[i].label = 0;
  // PCL 1.13's comparator joins only points whose labels ARE in its "exclude" set.
  auto exclude = std::make_shared<std::set<std::uint32_t>>(std::set<std::uint32_t>{0});
  auto comparator = std::make_shared<pcl::EuclideanClusterComparator<pcl::PointXYZ, pcl::Label>>();
  comparator->setInputCloud(pcl_stages.cloud);
  comparator->setLabels(labels);
  comparator->setExcludeLabels(exclude);
  comparator->setDistanceThreshold(0.012f, false);
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> occ(comparator);
  occ.setInputCloud(pcl_stages.cloud);
  pcl::PointCloud<pcl::Label> out;
  std::vector<pcl::PointIndices> found;
  occ.segment(out, found);
  std::size_t clusters = 0;
  for (const auto& c : found) clusters += c.indices.size() >= 12;
  return clusters;
}

void BM_PclOrganized(benchmark::State& state) {
  PclStages pcl_stages(frame(int(state.range(0))));
  std::size_t clusters = 0;
  for (auto _ : state) clusters = pcl_organized_clusters(pcl_stages);
  state.counters["objects"] = double(clusters);
}
BENCHMARK(BM_PclOrganized)->Arg(640)->Arg(160)->Unit(benchmark::kMillisecond);

// The same chain on the mug cloud, pose unknown (compare with BM_MugStages/1).
void BM_PclMugOrganized(benchmark::State& state) {
  const MugCloud* mug = mug_cloud();
  if (!mug) {
    state.SkipWithError("the mug cloud is not there (../shared/data/real or TABLEGRASP_MUG_PCD)");
    return;
  }
  PclStages pcl_stages(mug->cloud);
  std::size_t clusters = 0;
  for (auto _ : state) clusters = pcl_organized_clusters(pcl_stages);
  state.counters["objects"] = double(clusters);
}
BENCHMARK(BM_PclMugOrganized)->Unit(benchmark::kMillisecond);
#endif

}  // namespace
}  // namespace tablegrasp

BENCHMARK_MAIN();  // one main for all the bench_*.cpp of this binary
