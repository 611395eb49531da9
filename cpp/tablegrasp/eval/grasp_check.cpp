#include "tablegrasp/eval/grasp_check.hpp"

#include <algorithm>
#include <map>

namespace tablegrasp::eval {

namespace {

bool inside_any(const std::vector<sim::Shape>& shapes, const Vec3d& p) {
  return std::any_of(shapes.begin(), shapes.end(), [&](const sim::Shape& s) { return s.contains(p); });
}

// Sample points of a box given in the gripper frame by its lower and upper corners.
void box_samples(const Pose& T, const Vec3d& lo, const Vec3d& hi, std::vector<Vec3d>& out) {
  constexpr int kSteps = 4;
  for (int i = 0; i <= kSteps; ++i)
    for (int j = 0; j <= 1; ++j)
      for (int k = 0; k <= 2; ++k) {
        const Vec3d t(double(i) / kSteps, double(j), double(k) / 2);
        out.push_back(T * (lo + t.cwiseProduct(hi - lo)));
      }
}

}  // namespace

GraspCheck check_grasp(const sim::Scene& scene, int target, const grasping::GraspCandidate& grasp,
                       const grasping::RobotParams& robot) {
  GraspCheck result;
  auto fail = [&](std::string why) {
    result.failure = std::move(why);
    return result;
  };
  if (target < 0 || target >= int(scene.objects.size())) return fail("no true object under the segment");
  const sim::ObjectTruth& object = scene.objects[target];
  std::vector<sim::Shape> others = scene.environment;
  for (int i = 0; i < int(scene.objects.size()); ++i)
    if (i != target) others.insert(others.end(), scene.objects[i].parts.begin(), scene.objects[i].parts.end());
  const auto& g = robot.gripper;
  const Pose& T = grasp.pose;

  // Centre inside the true bounding box (object frame: centred in x-y, from the surface up).
  const Vec3d local = object.pose.inverse() * T.translation();
  // Up: slack of half the fingers' vertical reach, for pitched fingers closing on a low object.
  const Vec3d half = object.dimensions_m / 2 + Vec3d::Constant(0.005);
  const double up_slack = 0.005 + g.gripper_height_m / 2 * std::abs(T.linear()(2, 2));
  if (std::abs(local.x()) > half.x() || std::abs(local.y()) > half.y() || local.z() < -0.005 ||
      local.z() > object.dimensions_m.z() + up_slack)
    return fail("gripper centre outside the object's bounds");

  // The closing segments between the finger tips (across the fingers' height, near the tips) cross the object.
  bool hits = false;
  for (double along : {0.0, -0.01, -0.02})
    for (double up = -0.45; up <= 0.45 && !hits; up += 0.15)
      for (double t = -g.max_opening_m / 2; t <= g.max_opening_m / 2 && !hits; t += 0.001)
        hits = inside_any(object.parts, T * Vec3d(along, t, up * g.gripper_height_m));
  if (!hits) return fail("closing segment misses the object");

  const double open = g.max_opening_m / 2;
  std::vector<Vec3d> fingers, palm;
  auto gripper_samples = [&](const Pose& at) {
    fingers.clear();
    palm.clear();
    for (double side : {-1.0, 1.0}) {
      const double y0 = side * open, y1 = side * (open + g.finger_thickness_m);
      box_samples(at, Vec3d(-g.finger_length_m, std::min(y0, y1), -g.gripper_height_m / 2),
                  Vec3d(0, std::max(y0, y1), g.gripper_height_m / 2), fingers);
    }
    box_samples(at, Vec3d(-g.finger_length_m - 0.03, -open - g.finger_thickness_m, -g.gripper_height_m / 2),
                Vec3d(-g.finger_length_m, open + g.finger_thickness_m, g.gripper_height_m / 2), palm);
  };

  gripper_samples(T);
  for (const Vec3d& p : fingers)
    if (inside_any(object.parts, p)) return fail("the object is wider than the open gripper (a finger cuts into it)");

  // The approach from the pre-grasp, in 1 cm steps.
  const Vec3d from = grasp.pre_grasp.translation(), to = T.translation();
  const int steps = std::max(1, int(std::ceil((to - from).norm() / 0.01)));
  for (int s = 0; s <= steps; ++s) {
    Pose at = T;
    at.translation() = from + (to - from) * (double(s) / steps);
    gripper_samples(at);
    for (const Vec3d& p : fingers) {
      if (inside_any(others, p)) return fail("a finger hits the surroundings on the approach");
      if (inside_any(object.parts, p)) return fail("a finger hits the object on the approach");
    }
    for (const Vec3d& p : palm)
      if (inside_any(others, p)) return fail("the palm hits the surroundings on the approach");
  }

  // The forearm behind the wrist at the grasp.
  const Vec3d x = T.linear().col(0), y = T.linear().col(1), z = T.linear().col(2);
  const Vec3d wrist = T.translation() - g.finger_length_m * x;
  for (double s = 0; s <= robot.arm.forearm_length_m; s += 0.02)
    for (const Vec3d& offset :
         {Vec3d::Zero().eval(), (0.03 * y).eval(), (-0.03 * y).eval(), (0.03 * z).eval(), (-0.03 * z).eval()})
      if (inside_any(others, wrist - s * x + offset)) return fail("the forearm hits the surroundings");

  result.plausible = true;
  return result;
}

int true_object_of(const sim::Scene& scene, const std::vector<std::uint16_t>& truth_labels,
                   const std::vector<int>& pixels) {
  std::map<std::uint16_t, int> votes;
  for (int p : pixels)
    if (p >= 0 && p < int(truth_labels.size()) && truth_labels[p] >= sim::kFirstObjectLabel) ++votes[truth_labels[p]];
  std::uint16_t best = 0;
  int best_votes = 0;
  for (const auto& [label, n] : votes)
    if (n > best_votes) best = label, best_votes = n;
  for (int i = 0; i < int(scene.objects.size()); ++i)
    if (scene.objects[i].label == best) return i;
  return -1;
}

std::vector<GraspTrial> grasp_trials(const sim::Scene& scene, const std::vector<std::uint16_t>& truth_labels,
                                     const SegmentationResult& segmentation,
                                     const std::vector<grasping::ObjectGrasps>& plans,
                                     const grasping::RobotParams& robot, int min_visible_pixels) {
  // The largest segment of each true object.
  std::vector<int> segment_of(scene.objects.size(), -1);
  for (int s = 0; s < int(segmentation.objects.size()); ++s) {
    const int t = true_object_of(scene, truth_labels, segmentation.objects[s].pixels);
    if (t >= 0 && (segment_of[t] < 0 ||
                   segmentation.objects[s].pixels.size() > segmentation.objects[segment_of[t]].pixels.size()))
      segment_of[t] = s;
  }
  std::vector<GraspTrial> trials;
  for (int t = 0; t < int(scene.objects.size()); ++t) {
    if (scene.objects[t].num_pixels < min_visible_pixels) continue;
    GraspTrial trial;
    trial.truth_index = t;
    trial.object_type = scene.objects[t].type;
    const int s = segment_of[t];
    trial.detected = s >= 0;
    if (s >= 0) {
      const int id = trial.segment_id = segmentation.objects[s].id;
      for (const auto& plan : plans) {
        if (plan.object_id != id) continue;
        if (const grasping::GraspCandidate* c = plan.chosen()) {
          trial.has_grasp = true;
          trial.grasp_type = c->type;
          trial.arm = c->arm;
          trial.check = check_grasp(scene, t, *c, robot);
        } else {
          trial.no_grasp_reason = plan.reason;
        }
      }
    }
    trials.push_back(std::move(trial));
  }
  return trials;
}

}  // namespace tablegrasp::eval
