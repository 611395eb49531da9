#pragma once
// The tablegrasp ROS node. FrameProcessor does the work of one frame without ROS communication
// (messages in, messages out), so it can be benchmarked and tested alone; TablegraspNode wires it
// to topics, tf, the service and the parameter server.
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tablegrasp_msgs/GraspArray.h>
#include <tablegrasp_msgs/ObjectArray.h>
#include <tablegrasp_msgs/PlanGrasps.h>
#include <tablegrasp_msgs/Table.h>
#include <tablegrasp_msgs/TrackArray.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "node_params.hpp"
#include "tablegrasp/core/stopwatch.hpp"
#include "tablegrasp/io/pcd.hpp"

namespace tablegrasp::ros_bridge {

// Wall-clock and this thread's CPU milliseconds since construction. The node's cost is counted in
// CPU time: on a loaded machine a publish() that wakes a subscriber may wait for it on the wall clock.
class FrameTimer {
 public:
  FrameTimer() : cpu_start_ms_(thread_cpu_ms()) {}
  double wall_ms() const { return wall_.elapsed_ms(); }
  double cpu_ms() const { return thread_cpu_ms() - cpu_start_ms_; }

 private:
  static double thread_cpu_ms();
  Stopwatch wall_;
  double cpu_start_ms_;
};

// The last kWindow values of a per-frame time: bounded memory however long the node runs.
class RecentTimes {
 public:
  static constexpr std::size_t kWindow = 1000;
  void add(double ms) {
    if (values_.size() < kWindow) {
      values_.push_back(ms);
    } else {
      values_[next_] = ms;
    }
    next_ = (next_ + 1) % kWindow;
  }
  double median() const;  // NaN when empty

 private:
  std::vector<double> values_;
  std::size_t next_ = 0;
};

// Where one frame's time went, milliseconds.
struct FrameTimings {
  double conversion_ms = 0;   // messages -> library types
  double library_ms = 0;      // segmentation, tracking (and planning, when every frame)
  double library_cpu_ms = 0;  // ...in CPU time
  double messages_ms = 0;     // results -> messages
};

// One frame's transforms, as the node looked them up (or not).
struct FramePoses {
  std::optional<Pose> T_base_camera;  // absent: estimated from the scene
  std::optional<Pose> T_odom_base;    // absent: no odometry (the tracker assumes no motion)
};

class FrameProcessor {
 public:
  FrameProcessor(const NodeOptions& options, const LibraryParams& params);

  // Segments and tracks one frame and fills the output messages. Throws tablegrasp::Error naming
  // the problem for a frame that cannot be used (encoding, size, camera_info, depth): the caller
  // skips it, and the tracker's state is as before.
  void process_depth(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info, const FramePoses& poses);
  void process_cloud(const sensor_msgs::PointCloud2& cloud, const FramePoses& poses);

  // Grasps on the last processed frame for one track (or every object: track_id -1), into `out`.
  // False with a message when there is no frame, or the track was not seen in it.
  bool plan_grasps(int track_id, tablegrasp_msgs::GraspArray& out, std::string& message);

  const tablegrasp_msgs::Table& table() const { return table_; }
  const tablegrasp_msgs::ObjectArray& objects() const { return objects_; }
  const tablegrasp_msgs::TrackArray& tracks() const { return tracks_; }
  // With plan_every_frame this frame's grasps, else the last ~plan_grasps answer on this frame.
  const tablegrasp_msgs::GraspArray& grasps() const { return grasps_; }
  // Markers and the label image are filled on request (they cost a copy nobody may want).
  void fill_markers(visualization_msgs::MarkerArray& out) const;
  void fill_labels(sensor_msgs::Image& out) const;
  const FrameTimings& timings() const { return timings_; }

 private:
  void after_segmentation(const SegmentationResult& r, const ros::Time& stamp, const FramePoses& poses,
                          const Camera& view, const FrameTimer& library);
  void fill_table(const perception::SupportPlane& plane, tablegrasp_msgs::Table& table) const;
  void fill_objects(const SegmentationResult& r);
  void fill_tracks(const SegmentationResult& r, const std::vector<tracking::Track>& tracks);
  void fill_grasps(const std::vector<grasping::ObjectGrasps>& plans, tablegrasp_msgs::GraspArray& out) const;
  int track_of_object(int object_id) const;

  Pipeline pipeline_;
  tracking::Tracker tracker_;
  grasping::GraspPlanner planner_;
  bool plan_every_frame_;
  bool has_frame_ = false;                      // the pipeline holds a good frame (the last one processed)
  bool planner_has_frame_ = false;              // ...and the planner has taken it...
  int planner_surface_ = 0;                     // ...for the objects of this support surface
  bool has_tracked_ = false;                    // the tracker has seen a frame (previous_* hold it)
  const SegmentationResult* result_ = nullptr;  // the pipeline's, of the last good frame
  std::optional<Pose> previous_T_odom_base_;
  ros::Time previous_stamp_;
  std_msgs::Header header_;  // of the last frame: its stamp, the base frame
  std::vector<tracking::Detection> detections_;
  std::vector<std::uint8_t> scratch_;
  OrganizedCloud cloud_;
  std::optional<CameraIntrinsics> cloud_intrinsics_;  // estimated once per cloud size
  tablegrasp_msgs::Table table_;
  tablegrasp_msgs::ObjectArray objects_;
  tablegrasp_msgs::TrackArray tracks_;
  tablegrasp_msgs::GraspArray grasps_;
  FrameTimings timings_;
};

class TablegraspNode {
 public:
  TablegraspNode(ros::NodeHandle& node, ros::NodeHandle& private_node, const NodeOptions& options,
                 const LibraryParams& params);
  ~TablegraspNode();
  // A summary of the frames so far: counts and the median timings.
  std::string statistics() const;

 private:
  void on_depth(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info);
  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& cloud);
  // One frame: its transforms, `process` (the processor's call), publishing; a frame that cannot
  // be used is skipped with a warning.
  // (A template: a std::function holding the callback's captures would allocate every frame.)
  template <class Process>
  void handle_frame(const std_msgs::Header& header, const Process& process);
  bool on_plan_grasps(tablegrasp_msgs::PlanGrasps::Request& request, tablegrasp_msgs::PlanGrasps::Response& response);
  // The transforms at `stamp`; false (with a warning) when the frame must be skipped.
  bool look_up_poses(const std::string& camera_frame, const ros::Time& stamp, FramePoses& poses);
  // The transform target <- source at `stamp`; when `wait`, polls up to ~tf_timeout_s for it.
  std::optional<Pose> wait_for_transform(const std::string& target, const std::string& source, const ros::Time& stamp,
                                         bool wait);
  void publish(const FrameTimer& callback, double tf_ms);
  void skip(const std::string& why);

  NodeOptions options_;
  FrameProcessor processor_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>> sync_;
  ros::Subscriber cloud_sub_;
  ros::Publisher table_pub_, objects_pub_, tracks_pub_, grasps_pub_, markers_pub_, labels_pub_;
  ros::ServiceServer plan_service_;
  visualization_msgs::MarkerArray markers_;
  sensor_msgs::Image labels_;
  bool camera_pose_seen_ = false, said_pose_estimated_ = false, said_no_odometry_ = false, said_distortion_ = false;
  std::map<std::string, ros::WallTime> last_warning_;  // per kind of skipped frame
  int received_ = 0, processed_ = 0, skipped_ = 0;
  ros::WallTimer watchdog_;  // warns when images come without their camera_info
  int images_seen_ = 0, images_at_last_check_ = 0, received_at_last_check_ = 0;
  // Per processed frame: the library (wall), the node's own part (CPU and wall) and its pieces (wall).
  RecentTimes library_ms_, overhead_cpu_ms_, overhead_ms_, tf_ms_, conversion_ms_, messages_ms_, publish_ms_;
};

}  // namespace tablegrasp::ros_bridge
