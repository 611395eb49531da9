#include "node.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>
#include <thread>

#include "ros_convert.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/tracking/detections.hpp"

namespace tablegrasp::ros_bridge {
namespace {

constexpr double kWarningPeriodS = 2.0;   // throttled warnings: at most one per this many seconds
constexpr double kWatchdogPeriodS = 5.0;  // how often unpaired images are looked for

std_msgs::ColorRGBA colour(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r, c.g = g, c.b = b, c.a = a;
  return c;
}

}  // namespace

double RecentTimes::median() const {
  if (values_.empty()) return NAN;
  std::vector<double> sorted = values_;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
  return sorted[sorted.size() / 2];
}

double FrameTimer::thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// ---- FrameProcessor -------------------------------------------------------------------------

FrameProcessor::FrameProcessor(const NodeOptions& options, const LibraryParams& params)
    : pipeline_(params.pipeline),
      tracker_(params.tracker),
      planner_(params.robot, params.grasping),
      plan_every_frame_(options.plan_every_frame) {
  header_.frame_id = options.base_frame;
}

void FrameProcessor::process_depth(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info,
                                   const FramePoses& poses) {
  const Stopwatch conversion;
  Camera camera = camera_from_info(info);
  camera.T_base_camera = poses.T_base_camera;
  const DepthImage depth = depth_from_image(image, camera.intrinsics, scratch_);
  timings_.conversion_ms = conversion.elapsed_ms();

  const FrameTimer library;
  has_frame_ = planner_has_frame_ = false;  // the pipeline's buffers are about to change
  const SegmentationResult& r = pipeline_.segment(depth, camera);
  camera.T_base_camera = r.T_base_camera;  // as given, or as estimated
  after_segmentation(r, image.header.stamp, poses, camera, library);
}

void FrameProcessor::process_cloud(const sensor_msgs::PointCloud2& message, const FramePoses& poses) {
  const Stopwatch conversion;
  cloud_from_points(message, cloud_);
  if (!cloud_intrinsics_ || cloud_intrinsics_->width != cloud_.width || cloud_intrinsics_->height != cloud_.height) {
    io::PcdCloud pcd;  // the intrinsics are estimated once per cloud size
    pcd.width = cloud_.width;
    pcd.height = cloud_.height;
    pcd.points = cloud_.points;
    cloud_intrinsics_ = io::estimate_intrinsics(pcd);
  }
  timings_.conversion_ms = conversion.elapsed_ms();

  const FrameTimer library;
  has_frame_ = planner_has_frame_ = false;
  const SegmentationResult& r = pipeline_.segment_cloud(cloud_, poses.T_base_camera, cloud_intrinsics_->fx);
  Camera camera;
  camera.intrinsics = *cloud_intrinsics_;
  camera.T_base_camera = r.T_base_camera;
  after_segmentation(r, message.header.stamp, poses, camera, library);
}

void FrameProcessor::after_segmentation(const SegmentationResult& r, const ros::Time& stamp, const FramePoses& poses,
                                        const Camera& view, const FrameTimer& library) {
  if (r.num_valid == 0) throw InvalidArgument("the depth image has no valid pixel");
  if (has_tracked_ && stamp < previous_stamp_) {
    // Time went backwards (a bag played again, --loop): the tracks belong to another time.
    tracker_.reset();
    has_tracked_ = false;
  }
  const double dt = has_tracked_ ? (stamp - previous_stamp_).toSec() : NAN;
  std::optional<Pose> T_prev_curr;
  if (has_tracked_ && poses.T_odom_base && previous_T_odom_base_)
    T_prev_curr = previous_T_odom_base_->inverse() * *poses.T_odom_base;
  tracking::detections_of(r.objects, detections_);
  const std::vector<tracking::Track>& tracks = tracker_.update(detections_, T_prev_curr, dt, &view);
  has_tracked_ = true;
  previous_stamp_ = stamp;
  previous_T_odom_base_ = poses.T_odom_base;
  has_frame_ = true;
  result_ = &r;
  std::vector<grasping::ObjectGrasps> plans;
  if (plan_every_frame_) {
    planner_.set_frame(pipeline_.grasp_frame(), &pipeline_.thread_pool());
    planner_has_frame_ = true;
    planner_surface_ = 0;
    plans = planner_.plan_all(&pipeline_.thread_pool());
  }
  timings_.library_ms = library.wall_ms();
  timings_.library_cpu_ms = library.cpu_ms();

  const Stopwatch messages;
  header_.stamp = stamp;
  fill_table(r.plane, table_);
  fill_objects(r);
  fill_tracks(r, tracks);
  if (plan_every_frame_) {
    fill_grasps(plans, grasps_);
  } else {
    grasps_.objects.clear();  // the last service answer was for an older frame
  }
  timings_.messages_ms = messages.elapsed_ms();
}

void FrameProcessor::fill_table(const perception::SupportPlane& p, tablegrasp_msgs::Table& table) const {
  table.header = header_;
  table.found = p.found;
  table.reason = p.reason;
  vector_to_msg(p.plane.normal, table.normal);
  table.offset = p.plane.offset;
  table.height_m = p.height_m;
  table.hull.resize(p.hull.size());
  for (std::size_t i = 0; i < p.hull.size(); ++i)
    point_to_msg(Vec3d(p.hull[i].x(), p.hull[i].y(), p.plane.height_at(p.hull[i])), table.hull[i]);
  table.hull_edge_open = p.hull_edge_open;
  table.num_inliers = p.num_inliers;
}

void FrameProcessor::fill_objects(const SegmentationResult& r) {
  objects_.header = header_;
  objects_.objects.resize(r.objects.size());
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const perception::ObjectSegment& o = r.objects[i];
    tablegrasp_msgs::Object& m = objects_.objects[i];
    m.id = o.id;
    m.track_id = -1;
    for (const tracking::Track& t : tracker_.tracks())
      if (t.detection == int(i)) m.track_id = t.id;
    pose_to_msg(o.box_pose, m.pose);
    vector_to_msg(o.extent_m, m.size);
    point_to_msg(o.centroid, m.centroid);
    m.height_m = float(o.height_m);
    m.base_m = float(o.base_m);
    m.num_points = int(o.pixels.size());
    m.surface = o.surface;
  }
  objects_.surfaces.resize(r.planes.size());
  for (std::size_t k = 0; k < r.planes.size(); ++k) fill_table(r.planes[k], objects_.surfaces[k]);
  objects_.rejected.resize(r.rejected.size());
  for (std::size_t i = 0; i < r.rejected.size(); ++i) {
    objects_.rejected[i].reason = r.rejected[i].reason;
    objects_.rejected[i].num_points = r.rejected[i].num_points;
    point_to_msg(r.rejected[i].centroid, objects_.rejected[i].centroid);
  }
}

void FrameProcessor::fill_tracks(const SegmentationResult& r, const std::vector<tracking::Track>& tracks) {
  tracks_.header = header_;
  tracks_.tracks.resize(tracks.size());
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const tracking::Track& t = tracks[i];
    tablegrasp_msgs::Track& m = tracks_.tracks[i];
    m.id = t.id;
    m.status = tracking::track_status_name(t.status);
    point_to_msg(t.position, m.position);
    vector_to_msg(t.velocity, m.velocity);
    vector_to_msg(t.extent_m, m.extent);
    m.object = t.detection >= 0 ? r.objects[std::size_t(t.detection)].id : -1;
  }
}

int FrameProcessor::track_of_object(int object_id) const {
  for (const tablegrasp_msgs::Object& o : objects_.objects)
    if (o.id == object_id) return o.track_id;
  return -1;
}

void FrameProcessor::fill_grasps(const std::vector<grasping::ObjectGrasps>& plans,
                                 tablegrasp_msgs::GraspArray& out) const {
  out.header = header_;
  out.objects.resize(plans.size());
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const grasping::ObjectGrasps& plan = plans[i];
    tablegrasp_msgs::ObjectGrasps& m = out.objects[i];
    m.object_id = plan.object_id;
    m.track_id = track_of_object(plan.object_id);
    m.reason = plan.reason;
    m.grasps.resize(plan.ranked.size());
    for (std::size_t k = 0; k < plan.ranked.size(); ++k) {
      const grasping::GraspCandidate& c = plan.candidates[std::size_t(plan.ranked[k])];
      tablegrasp_msgs::Grasp& g = m.grasps[k];
      pose_to_msg(c.pose, g.pose);
      pose_to_msg(c.pre_grasp, g.pre_grasp);
      g.width_m = c.width_m;
      g.score = c.score;
      g.type = grasping::grasp_type_name(c.type);
      g.arm = grasping::arm_name(c.arm);
      const std::vector<grasping::Waypoint> waypoints = planner_.waypoints(c);
      g.waypoints.resize(waypoints.size());
      for (std::size_t w = 0; w < waypoints.size(); ++w) {
        g.waypoints[w].name = waypoints[w].name;
        pose_to_msg(waypoints[w].pose, g.waypoints[w].pose);
        g.waypoints[w].opening_m = waypoints[w].opening_m;
      }
    }
  }
}

bool FrameProcessor::plan_grasps(int track_id, tablegrasp_msgs::GraspArray& out, std::string& message) {
  out = tablegrasp_msgs::GraspArray();
  out.header = header_;
  if (!has_frame_) {
    message = "no frame processed yet (or the last one could not be used)";
    return false;
  }
  int object_id = 0;
  if (track_id >= 0) {
    for (const tablegrasp_msgs::Track& t : tracks_.tracks)
      if (t.id == track_id) object_id = t.object > 0 ? t.object : -1;
    if (object_id == 0) {
      message = "no track " + std::to_string(track_id) + " (see ~tracks)";
      return false;
    }
    if (object_id < 0) {
      message = "track " + std::to_string(track_id) + " was not seen in the last frame";
      return false;
    }
  } else if (track_id != -1) {
    message = "track_id must be a track's id or -1 (every object)";
    return false;
  }
  // Every object of the primary surface, or the one asked for on its own surface.
  const int surface = object_id > 0 ? result_->surface_of(object_id) : 0;
  if (!planner_has_frame_ || planner_surface_ != surface) {
    planner_.set_frame(pipeline_.grasp_frame(surface), &pipeline_.thread_pool());
    planner_has_frame_ = true;
    planner_surface_ = surface;
  }
  const std::vector<grasping::ObjectGrasps> plans =
      object_id > 0 ? std::vector<grasping::ObjectGrasps>{planner_.plan_object(object_id)}
                    : planner_.plan_all(&pipeline_.thread_pool());
  fill_grasps(plans, out);
  grasps_ = out;  // for the markers
  return true;
}

void FrameProcessor::fill_markers(visualization_msgs::MarkerArray& out) const {
  out.markers.clear();
  visualization_msgs::Marker clear;
  clear.header = header_;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  visualization_msgs::Marker base;
  base.header = header_;
  base.action = visualization_msgs::Marker::ADD;
  base.pose.orientation.w = 1.0;
  if (table_.found && !table_.hull.empty()) {
    visualization_msgs::Marker hull = base;
    hull.ns = "table";
    hull.type = visualization_msgs::Marker::LINE_STRIP;
    hull.scale.x = 0.01;
    hull.color = colour(0.1f, 0.8f, 0.2f, 1.0f);
    hull.points = table_.hull;
    hull.points.push_back(table_.hull.front());
    out.markers.push_back(hull);
  }
  for (const tablegrasp_msgs::Object& o : objects_.objects) {
    visualization_msgs::Marker box = base;
    box.ns = "objects";
    box.id = o.id;
    box.type = visualization_msgs::Marker::CUBE;
    box.pose = o.pose;
    box.scale = o.size;
    box.color = colour(0.2f, 0.4f, 1.0f, 0.5f);
    out.markers.push_back(box);
    visualization_msgs::Marker text = base;
    text.ns = "track_ids";
    text.id = o.id;
    text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    text.pose.position = o.pose.position;
    text.pose.position.z += o.size.z / 2 + 0.05;
    text.scale.z = 0.05;
    text.color = colour(1.0f, 1.0f, 1.0f, 1.0f);
    text.text = o.track_id >= 0 ? "track " + std::to_string(o.track_id) : "object " + std::to_string(o.id);
    out.markers.push_back(text);
  }
  for (const tablegrasp_msgs::ObjectGrasps& g : grasps_.objects) {
    if (g.grasps.empty()) continue;
    visualization_msgs::Marker arrow = base;  // the chosen grasp: from the pre-grasp to the grasp
    arrow.ns = "grasps";
    arrow.id = g.object_id;
    arrow.type = visualization_msgs::Marker::ARROW;
    arrow.points = {g.grasps.front().pre_grasp.position, g.grasps.front().pose.position};
    arrow.scale.x = 0.01, arrow.scale.y = 0.02, arrow.scale.z = 0.03;
    arrow.color = colour(1.0f, 0.5f, 0.0f, 1.0f);
    out.markers.push_back(arrow);
  }
}

void FrameProcessor::fill_labels(sensor_msgs::Image& out) const {
  image_from_labels(result_->labels, result_->width, result_->height, out);
  out.header.stamp = header_.stamp;
}

// ---- TablegraspNode -------------------------------------------------------------------------

TablegraspNode::TablegraspNode(ros::NodeHandle& node, ros::NodeHandle& private_node, const NodeOptions& options,
                               const LibraryParams& params)
    : options_(options), processor_(options, params), tf_listener_(tf_buffer_) {
  table_pub_ = private_node.advertise<tablegrasp_msgs::Table>("table", 5);
  objects_pub_ = private_node.advertise<tablegrasp_msgs::ObjectArray>("objects", 5);
  tracks_pub_ = private_node.advertise<tablegrasp_msgs::TrackArray>("tracks", 5);
  grasps_pub_ = private_node.advertise<tablegrasp_msgs::GraspArray>("grasps", 5);
  markers_pub_ = private_node.advertise<visualization_msgs::MarkerArray>("markers", 2);
  labels_pub_ = private_node.advertise<sensor_msgs::Image>("labels", 2);
  plan_service_ = private_node.advertiseService("plan_grasps", &TablegraspNode::on_plan_grasps, this);
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (options.input == "cloud") {
    cloud_sub_ = node.subscribe("camera/depth/points", options.queue_size, &TablegraspNode::on_cloud, this, hints);
    ROS_INFO("tablegrasp: segmenting %s", cloud_sub_.getTopic().c_str());
  } else {
    image_sub_.subscribe(node, "camera/depth/image_raw", options.queue_size, hints);
    info_sub_.subscribe(node, "camera/depth/camera_info", options.queue_size, hints);
    sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(
        image_sub_, info_sub_, options.queue_size);
    sync_->registerCallback(&TablegraspNode::on_depth, this);
    // Images without a camera_info of the same stamp never reach on_depth: say so.
    image_sub_.registerCallback([this](const sensor_msgs::ImageConstPtr&) { ++images_seen_; });
    watchdog_ = node.createWallTimer(ros::WallDuration(kWatchdogPeriodS), [this](const ros::WallTimerEvent&) {
      if (images_seen_ > images_at_last_check_ && received_ == received_at_last_check_)
        ROS_WARN("tablegrasp: %d images on %s but none with a camera_info of the same stamp on %s",
                 images_seen_ - images_at_last_check_, image_sub_.getTopic().c_str(), info_sub_.getTopic().c_str());
      images_at_last_check_ = images_seen_;
      received_at_last_check_ = received_;
    });
    ROS_INFO("tablegrasp: segmenting %s with %s", image_sub_.getTopic().c_str(), info_sub_.getTopic().c_str());
  }
}

TablegraspNode::~TablegraspNode() = default;

void TablegraspNode::skip(const std::string& why) {
  ++skipped_;
  // Throttled per kind of problem (the message without its numbers), so each kind is reported.
  std::string kind;
  for (const char c : why)
    if (!std::isdigit(static_cast<unsigned char>(c))) kind += c;
  const ros::WallTime now = ros::WallTime::now();
  auto [last, first_time] = last_warning_.try_emplace(kind, now);
  if (!first_time && (now - last->second).toSec() < kWarningPeriodS) return;
  last->second = now;
  ROS_WARN("tablegrasp: frame skipped: %s", why.c_str());
}

std::optional<Pose> TablegraspNode::wait_for_transform(const std::string& target, const std::string& source,
                                                       const ros::Time& stamp, bool wait) {
  // Polled on the wall clock: with use_sim_time a paused or finished bag stops ROS time, and
  // tf2's own waiting would then never end.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.tf_timeout_s);
  for (;;) {
    std::string error;
    if (tf_buffer_.canTransform(target, source, stamp, &error)) {
      const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(target, source, stamp);
      return pose_from_transform(t.transform, (target + " <- " + source).c_str());
    }
    if (!wait || std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

bool TablegraspNode::look_up_poses(const std::string& camera_frame, const ros::Time& stamp, FramePoses& poses) {
  if (camera_frame.empty()) {
    skip("the image has no frame_id");
    return false;
  }
  try {
    // Wait for the transform while it may still come: before the first one, or for a frame tf
    // knows (its transform for this stamp may be on its way). An unknown frame fails at once.
    const bool may_come = !camera_pose_seen_ || tf_buffer_._frameExists(camera_frame);
    poses.T_base_camera = wait_for_transform(options_.base_frame, camera_frame, stamp, may_come);
    if (!poses.T_base_camera) {
      if (camera_pose_seen_) {  // tf had it before: a gap, not a camera without kinematics
        skip("no transform " + options_.base_frame + " <- " + camera_frame + " at the image's stamp");
        return false;
      }
      if (!said_pose_estimated_)
        ROS_INFO("tablegrasp: no transform %s <- %s: the camera pose is estimated from the scene",
                 options_.base_frame.c_str(), camera_frame.c_str());
      said_pose_estimated_ = true;
    }
    camera_pose_seen_ |= poses.T_base_camera.has_value();
    if (!options_.odom_frame.empty() && tf_buffer_._frameExists(options_.odom_frame)) {
      poses.T_odom_base = wait_for_transform(options_.odom_frame, options_.base_frame, stamp, true);
      if (!poses.T_odom_base) {
        skip("no odometry " + options_.odom_frame + " <- " + options_.base_frame + " at the image's stamp");
        return false;
      }
    } else if (!said_no_odometry_) {
      ROS_INFO("tablegrasp: no frame '%s' in tf: the tracker assumes the robot stands still",
               options_.odom_frame.c_str());
      said_no_odometry_ = true;
    }
  } catch (const std::exception& e) {  // tf2 lookup errors, a non-rigid transform
    skip(e.what());
    return false;
  }
  return true;
}

template <class Process>
void TablegraspNode::handle_frame(const std_msgs::Header& header, const Process& process) {
  const FrameTimer callback;
  ++received_;
  FramePoses poses;
  const Stopwatch tf_time;
  if (!look_up_poses(header.frame_id, header.stamp, poses)) return;
  const double tf_ms = tf_time.elapsed_ms();
  try {
    process(poses);
  } catch (const std::exception& e) {
    skip(e.what());
    return;
  }
  publish(callback, tf_ms);
}

void TablegraspNode::on_depth(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info) {
  if (!said_distortion_ && has_distortion(*info)) {
    ROS_WARN(
        "tablegrasp: %s has lens distortion; tablegrasp takes the image as undistorted (pinhole K): "
        "use the driver's rectified depth image (image_rect_raw) if it has one",
        info_sub_.getTopic().c_str());
    said_distortion_ = true;
  }
  handle_frame(image->header, [&](const FramePoses& poses) { processor_.process_depth(*image, *info, poses); });
}

void TablegraspNode::on_cloud(const sensor_msgs::PointCloud2ConstPtr& cloud) {
  handle_frame(cloud->header, [&](const FramePoses& poses) { processor_.process_cloud(*cloud, poses); });
}

void TablegraspNode::publish(const FrameTimer& callback, double tf_ms) {
  const Stopwatch publishing;
  table_pub_.publish(processor_.table());
  objects_pub_.publish(processor_.objects());
  tracks_pub_.publish(processor_.tracks());
  if (options_.plan_every_frame) grasps_pub_.publish(processor_.grasps());
  if (markers_pub_.getNumSubscribers() > 0) {
    processor_.fill_markers(markers_);
    markers_pub_.publish(markers_);
  }
  if (labels_pub_.getNumSubscribers() > 0) {
    processor_.fill_labels(labels_);
    labels_pub_.publish(labels_);
  }
  ++processed_;
  const double library_ms = processor_.timings().library_ms;
  library_ms_.add(library_ms);
  const FrameTimings& t = processor_.timings();
  overhead_cpu_ms_.add(callback.cpu_ms() - t.library_cpu_ms);
  overhead_ms_.add(callback.wall_ms() - library_ms);
  tf_ms_.add(tf_ms);
  conversion_ms_.add(t.conversion_ms);
  messages_ms_.add(t.messages_ms);
  publish_ms_.add(publishing.elapsed_ms());
}

bool TablegraspNode::on_plan_grasps(tablegrasp_msgs::PlanGrasps::Request& request,
                                    tablegrasp_msgs::PlanGrasps::Response& response) {
  try {
    response.success = processor_.plan_grasps(request.track_id, response.grasps, response.message);
  } catch (const std::exception& e) {
    response.success = false;
    response.message = e.what();
  }
  if (response.success) {
    grasps_pub_.publish(response.grasps);  // the answer on ~grasps too, for whoever listens
  } else {
    ROS_WARN("tablegrasp: ~plan_grasps: %s", response.message.c_str());
  }
  return true;  // the answer says whether it worked; false would look like a transport failure
}

std::string TablegraspNode::statistics() const {
  std::ostringstream out;
  out.precision(3);
  out << "tablegrasp_node: frames received " << received_ << ", processed " << processed_ << ", skipped " << skipped_
      << "; median ms per frame: library " << library_ms_.median() << ", node overhead " << overhead_cpu_ms_.median()
      << " CPU, " << overhead_ms_.median() << " wall (tf lookups " << tf_ms_.median() << ", conversion "
      << conversion_ms_.median() << ", messages " << messages_ms_.median() << ", publishing " << publish_ms_.median()
      << ")";
  return out.str();
}

}  // namespace tablegrasp::ros_bridge
