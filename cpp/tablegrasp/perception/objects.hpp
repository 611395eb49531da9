#pragma once
// Objects on the support plane (article section 4.1, steps 6-8): candidates above the plane inside
// its (shrunk) hull, clustered on the image grid, and each cluster's shape.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tablegrasp/core/organized_cloud.hpp"
#include "tablegrasp/core/params.hpp"
#include "tablegrasp/perception/clustering.hpp"
#include "tablegrasp/perception/support_plane.hpp"

namespace tablegrasp::perception {

struct ObjectParams {
  double min_height_m = 0.006;  // least height above the plane (3 x 3 mean, or a thin ridge) of an object point...
  double min_height_noise_sigmas = 2.0;  // ...and this many standard deviations of its noise there (0: off)
  double max_height_m = 0.5;             // what rises beyond this above the plane is no object (a wall, a cupboard)
  double max_length_m = 1.0;             // ...nor what is longer than this (a wall, a counter's back along it)
  double hull_margin_m = 0.01;           // shrink the plane's hull by this (clears shelf walls)
  double hull_extension_m = 0.06;        // beyond the shrunk hull, points may still join objects...
  double min_inside_fraction =
      0.25;  // ...that have at least this share of their points inside it (or beyond open edges)
  double cluster_tolerance_m = 0.006;       // points closer than this, plus...
  double cluster_tolerance_per_m2 = 0.003;  // ...this times depth squared, plus...
  double cluster_tolerance_per_px = 1.5;    // ...this many pixel footprints per pixel apart, are one object
  int cluster_window_px = 1;           // image neighbours up to this far are compared (a border pass reaches further)
  int min_points = 8;                  // smaller clusters are noise...
  double min_size_m = 0.015;           // ...and so are those covering less visible surface than this squared
  double fragment_merge_factor = 2.0;  // a much smaller cluster this close (in tolerances) to a larger one joins it
  bool merge_container_pieces = true;  // a bowl's near wall and inner far wall (one rim) are one object
  double min_stack_step_m =
      0.02;  // an object standing on another's flat top rises at least this above it (0: never split)

  void visit(ParamVisitor& v);
  void validate() const;
};

// A structure the extractor found and did not take for an object, and why.
struct RejectedStructure {
  const char* reason = "";         // a fixed text (no allocation per frame)
  int num_points = 0;              // its points within the search space (up to a band above max_height_m)
  Vec3d centroid = Vec3d::Zero();  // of those points, base frame
};

struct ObjectSegment {
  int id = 0;                         // 1..N, its value in the label image
  int surface = 0;                    // the support surface it stands on (SegmentationResult::planes; 0 the primary)
  std::vector<int> pixels;            // row-major pixel indices
  Vec3d centroid = Vec3d::Zero();     // mean of the points, base frame
  double height_m = 0.0;              // top of the object above the plane
  double base_m = 0.0;                // its bottom above the plane: 0, or the top it stands on when stacked
  Vec3d major_axis = Vec3d::UnitX();  // principal axes of the points projected on the plane
  Vec3d minor_axis = Vec3d::UnitY();
  Vec3d extent_m = Vec3d::Zero();    // box size along major, minor, up (from base_m to height_m)
  Pose box_pose = Pose::Identity();  // box centre; x major, y minor, z the plane normal
};

// Throws InvalidArgument unless object.base_m is finite and >= 0; `who` begins the message.
void check_base(const ObjectSegment& object, const std::string& who);

class ObjectExtractor {
 public:
  explicit ObjectExtractor(const ObjectParams& params);

  // `height`: every point's signed distance to the plane (from SupportPlaneFinder::find).
  // `max_distance_m` is the search space's horizontal limit. `labels` (reused) receives the object
  // id per pixel, 0 elsewhere. `num_candidates` counts candidate points before clustering.
  // `focal_px`: the camera's focal length, for the pixel-footprint part of the cluster tolerance.
  // With a pool, the candidate pass runs in row bands and the objects' shapes in parallel on it.
  void extract(const OrganizedCloud& cloud, const SupportPlane& plane, const std::vector<float>& height,
               double max_distance_m, double focal_px, std::vector<ObjectSegment>& objects,
               std::vector<std::uint16_t>& labels, int& num_candidates, ThreadPool* pool = nullptr);

  // The shape of an object from its pixels (object.pixels, indices into `cloud`): centroid,
  // principal axes on the plane, extent, height above the plane, box pose (a ball's from its
  // fitted sphere). The box stands on object.base_m (0: the plane). For users with their own
  // segmentation (grasping::Frame).
  void describe(const OrganizedCloud& cloud, const Plane& plane, ObjectSegment& object);

  // The last extract()'s structures that were not objects (walls, cupboards, people: what rises
  // beyond max_height_m; the objects standing against them are kept).
  const std::vector<RejectedStructure>& rejected() const { return rejected_; }

 private:
  void describe(const OrganizedCloud& cloud, const Plane& plane, ObjectSegment& object,
                std::vector<float>& heights) const;
  bool is_surface_bump(const OrganizedCloud& cloud, const std::vector<float>& height, const std::vector<int>& cluster,
                       double area_m2, double focal_px);
  void reject_long_structures(std::vector<ObjectSegment>& objects, std::vector<std::uint16_t>& labels);
  void keep_spare_objects(std::vector<ObjectSegment>& objects, std::size_t kept);
  void separate_tall_structures(const OrganizedCloud& cloud, int min_points, float max_size_m);
  void merge_fragments(const OrganizedCloud& cloud, const std::vector<float>& height,
                       const OrganizedClustering::Tolerance& tolerance);
  bool seen_under(const OrganizedCloud& cloud, std::size_t c);
  void merge_container_pieces(const OrganizedCloud& cloud, const std::vector<float>& height, double focal_px);
  void split_stacked(const OrganizedCloud& cloud, const std::vector<float>& height, double focal_px);
  bool split_stacked(const OrganizedCloud& cloud, const std::vector<float>& height, double inv_f2, std::size_t c);
  void stand_on_neighbours(const OrganizedCloud& cloud, const std::vector<float>& height);
  static bool may_hold_a_stack(const OrganizedCloud& cloud, const std::vector<int>& cluster,
                               const std::vector<float>& height, double inv_f2, float min_height, double min_area,
                               float step);
  double share_under_footprint(const OrganizedCloud& cloud, const std::vector<int>& cluster, int m);
  double beside_walls(const OrganizedCloud& cloud, const std::vector<float>& height, const std::vector<int>& cluster,
                      int m, float low, double inv_f2);
  Vec2d mean_position(const OrganizedCloud& cloud, int pixel) const;
  bool footprint(const OrganizedCloud& cloud, const std::vector<int>& cluster, int m, std::uint8_t state,
                 ConvexRegion& region);
  void merge_bridged_pieces(const OrganizedCloud& cloud, const std::vector<float>& height, double focal_px);
  float sampled_height_quantile(const std::vector<int>& cluster, const std::vector<float>& height, double q);
  void attach_weak_pixels(const OrganizedCloud& cloud, const OrganizedClustering::Tolerance& tolerance,
                          std::vector<ObjectSegment>& objects, std::vector<std::uint16_t>& labels, std::size_t largest);
  void absorb(std::size_t into, std::size_t from);
  void compact_clusters();
  void mark_clusters(const OrganizedCloud& cloud, bool marked);
  std::vector<int>& add_cluster(float base_m);
  static std::optional<Eigen::Vector4d> fit_resting_sphere(const OrganizedCloud& cloud, const Plane& plane,
                                                           const ObjectSegment& object);

  ObjectParams params_;
  OrganizedClustering clustering_;
  std::vector<std::uint8_t> mask_;
  std::vector<std::vector<int>> weak_pixels_;                    // per row band: pixels for attach_weak_pixels
  std::vector<std::ptrdiff_t> attached_;                         // per object: the pixels attach_weak_pixels gave it
  ConvexRegion core_region_, outer_region_, seen_edges_region_;  // the hull's regions (see extract)
  std::vector<std::vector<int>> clusters_;  // the first num_clusters_ are this frame's, the rest spare
  std::vector<float> cluster_base_m_;       // per cluster of this frame: ObjectSegment::base_m
  int num_clusters_ = 0;
  std::vector<ObjectSegment> spare_objects_;   // objects the last frames had beyond this one's (their buffers)
  std::vector<int> cluster_of_;                // cluster index per pixel, for merging fragments
  std::vector<float> scratch_;                 // heights, for the public describe and the container merge
  std::vector<float> rim_tops_, bases_;        // per cluster: top and lowest heights (the merges)
  std::vector<std::pair<int, float>> raised_;  // clusters clear of the plane, lowest heights (stand_on_neighbours)
  std::vector<int> touches_;                   // per cluster: the raised one's foot pixels touching it
  std::vector<float> rim_depths_;              // per cluster: its rim's mean depth (the container merge)
  std::vector<int> touching_;                  // clusters touching one (the bridged merge)
  std::vector<int> merged_;                    // two clusters' points merged in row order (absorb)
  struct ImageBox {                            // pixel columns and rows, inclusive
    int u0, v0, u1, v1;
    void extend(int u, int v) {
      u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
    void extend(const ImageBox& b) { extend(b.u0, b.v0), extend(b.u1, b.v1); }
    bool near(const ImageBox& b, int gap) const {
      return u0 <= b.u1 + gap && b.u0 <= u1 + gap && v0 <= b.v1 + gap && b.v0 <= v1 + gap;
    }
  };
  std::vector<ImageBox> image_boxes_;         // per cluster (the fragment merge)
  std::vector<int> near_targets_;             // the clusters a fragment may join
  std::vector<std::uint8_t> holds_floating_;  // per cluster: may take the floating fragment (its handle)
  std::vector<int> column_low_;               // per column of a fragment: its lowest pixel (seen_under)
  struct Piece {
    bool valid = false;
    Vec2d centre = Vec2d::Zero();
    Vec3d top_centre = Vec3d::Zero();  // of the points near its top
    double flat_top_area = 0;
  };
  std::vector<Piece> pieces_;
  std::vector<std::vector<Vec3f>> rim_points_;  // per cluster, a sample of the points near its top
  // The stacked split's work: per pixel its index in the cluster at hand (-1 elsewhere); per
  // cluster point its flat-top component (by height rank), the flat points, state, the search
  // queue and the walls of a part beside a top.
  std::vector<int> index_in_cluster_, plateau_of_, plateau_rank_, flat_, queue_, walls_, stack_work_;
  std::vector<std::uint8_t> state_;
  struct Plateau {
    int root = 0, pixels = 0;
    double height_sum = 0, area = 0;
    float mean_height_m = 0;  // height_m(), kept for the sort
    float height_m() const { return float(height_sum / pixels); }
  };
  std::vector<Plateau> plateaus_;
  std::vector<RejectedStructure> rejected_;
  std::vector<std::uint8_t> footprint_cells_;       // a rejected structure's footprint on the ground plane
  std::vector<Vec2d> hull_points_, hull_;           // an upper part's or a top's footprint...
  ConvexRegion beside_region_, lower_top_region_;   // ...for the inside tests
  std::vector<std::vector<float>> object_heights_;  // the same per object, for extract's parallel describe
  std::vector<int> describe_order_;                 // the objects by size, the larger first
};

}  // namespace tablegrasp::perception
