#include "sequence_bag.hpp"

#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <vector>

#include "ros_convert.hpp"
#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/camera_file.hpp"
#include "tablegrasp/io/png.hpp"
#include "tablegrasp/io/sequence_file.hpp"
#include "tablegrasp/tracking/tracker.hpp"

namespace tablegrasp::ros_bridge {
namespace {

geometry_msgs::TransformStamped stamped(const Pose& pose, const std::string& parent, const std::string& child,
                                        const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  transform_from_pose(pose, t.transform);
  return t;
}

}  // namespace

SequenceBagSummary write_sequence_bag(const std::string& dir, const std::string& out,
                                      const SequenceBagOptions& options) {
  if (!(options.start_time_s > 0) || !std::isfinite(options.start_time_s) || options.start_time_s > 4.0e9)
    throw InvalidArgument("to-bag: the start time must be in (0, 4e9] s");
  if (!(options.frame_rate_hz >= 0) || !std::isfinite(options.frame_rate_hz))
    throw InvalidArgument("to-bag: the frame rate must be >= 0 Hz (0: the sequence's times)");
  const std::vector<io::SequenceEntry> entries = io::read_sequence(dir);
  if (entries.empty()) throw IoError(dir + ": the sequence has no frames");
  SequenceBagSummary summary;
  for (std::size_t k = 1; k < entries.size(); ++k) summary.odometry |= entries[k].odometry.has_value();

  rosbag::Bag bag;
  try {
    bag.open(out, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw IoError(out + ": cannot write the bag: " + e.what());
  }
  const double default_period_s = tracking::TrackerParams{}.frame_period_s;
  Pose T_odom_base = Pose::Identity();
  sensor_msgs::Image image;
  sensor_msgs::CameraInfo info;
  sensor_msgs::PointCloud2 points;
  OrganizedCloud cloud;
  double first_time = NAN;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const io::SequenceEntry& e = entries[k];
    const Camera camera = io::read_camera_file(e.camera);
    const DepthImage depth = io::read_depth_png(e.depth, camera);
    if (std::isnan(first_time)) first_time = std::isnan(e.time_s) ? 0.0 : e.time_s;
    const double t = options.frame_rate_hz > 0 ? k / options.frame_rate_hz
                     : std::isnan(e.time_s)    ? k * default_period_s
                                               : e.time_s - first_time;
    if (k > 0 && t <= summary.duration_s) throw InvalidArgument(e.depth + ": the frame times do not increase");
    summary.duration_s = t;
    const ros::Time stamp(options.start_time_s + t);

    tf2_msgs::TFMessage tf;
    if (summary.odometry) {
      if (k > 0 && e.odometry) T_odom_base = T_odom_base * *e.odometry;
      tf.transforms.push_back(stamped(T_odom_base, options.odom_frame, options.base_frame, stamp));
    }
    if (camera.T_base_camera) {
      summary.camera_pose = true;
      tf.transforms.push_back(stamped(*camera.T_base_camera, options.base_frame, options.camera_frame, stamp));
    }
    if (!tf.transforms.empty()) bag.write("/tf", stamp, tf);

    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = options.camera_frame;
    header.seq = std::uint32_t(k);
    if (options.cloud) {
      back_project(depth, camera.intrinsics, Pose::Identity(), cloud);
      points_from_cloud(cloud, points);
      points.header = header;
      bag.write(options.points_topic, stamp, points);
    } else {
      image_from_depth(depth, image);
      image.header = header;
      info_from_camera(camera.intrinsics, info);
      info.header = header;
      bag.write(options.info_topic, stamp, info);
      bag.write(options.depth_topic, stamp, image);
    }
    ++summary.frames;
  }
  bag.close();
  return summary;
}

}  // namespace tablegrasp::ros_bridge
