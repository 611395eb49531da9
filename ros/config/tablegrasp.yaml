# tablegrasp_node parameters with the library's defaults (generated: tablegrasp_node --print-params).
# Load into the node's namespace: rosparam load tablegrasp.yaml /tablegrasp
# robot: a preset (cosero, single_arm), or a preset with overrides of its fields, e.g.
#   robot: {preset: single_arm, arm: {max_reach_m: 0.8}}  (tablegrasp params lists the robot's fields)
robot: cosero
normals:  # integral-image normals
  smoothing_radius_px: 5  # half size of the normal window (fixed window)
  max_depth_change_factor: 0.04  # neighbours whose depth differs by more than this times the depth end a window (no normal across)
  depth_dependent_window: true  # use a window of constant metric size
  smoothing_radius_m: 0.02  # half size of the depth-dependent window
  stride_px: 0  # normals on every stride-th pixel of every stride-th row, each serving its block (1: all; 0: 2 from 320 px wide, else 1)
  max_hole_fraction: 0.1  # share of a window's neighbour pairs that may lack depth (sensor holes; 0: none, as the article)
support_plane:  # search space and RANSAC support plane
  max_tilt_deg: 20.0  # horizontal points: normal within this angle of +z; also bounds the plane's tilt
  max_height_m: 1.0  # search space: ignore points higher than this
  min_height_m: 0.2  # search space: ignore points lower than this (the floor; only with a known camera pose)
  max_distance_m: 3.0  # search space: ignore points farther than this horizontally from the robot
  inlier_distance_m: 0.012  # points within this distance of the plane are on it
  max_iterations: 50  # RANSAC hypotheses
  score_sample_points: 1500  # horizontal points each hypothesis is scored on
  min_inliers: 60  # fewer horizontal inliers than this at 640 x 480 (scaled by the image's pixel count, 12 at least): no plane
  seed: 0  # RANSAC random seed
  max_surfaces: 1  # support surfaces reported (shelf boards, a side table), each with its objects; 1: the largest only
objects:  # object candidates, clustering and shape
  min_height_m: 0.006  # least height above the plane of an object point: of its 3 x 3 mean, or of a thin ridge's line of three (a pen at a low resolution)
  min_height_noise_sigmas: 2.0  # that smoothed height also exceeds this many standard deviations of its noise at the point's depth, sigma(z) / 3 (Kinect: sigma(z) = 1.2 mm + 1.9 mm (z - 0.4 m)^2; 0: off): sensor noise far away is no object
  max_height_m: 0.5  # a structure rising beyond this above the plane is no object (a wall, a cupboard); the objects standing against it are kept
  max_length_m: 1.0  # a cluster longer than this on the ground plane is no object (a wall or a counter's back along the surface, inside its hull)
  hull_margin_m: 0.01  # shrink the plane's convex hull by this before the inside test (shelf walls)
  hull_extension_m: 0.06  # points this far beyond the shrunk hull join objects that are partly inside it (occluded table corners)
  min_inside_fraction: 0.25  # an object has at least this share of its points inside the shrunk hull or beyond its open edges (image border, hidden corner)
  cluster_tolerance_m: 0.006  # points closer than this (plus the depth term) are one object
  cluster_tolerance_per_m2: 0.003  # depth term of the tolerance: this times depth squared
  cluster_tolerance_per_px: 1.5  # resolution term of the tolerance: this times the pixel footprint (depth / focal) per pixel apart
  cluster_window_px: 1  # image neighbours up to this many pixels away are compared
  min_points: 8  # clusters with fewer points are dropped as noise
  min_size_m: 0.015  # clusters covering less visible surface than a square of this side are dropped
  fragment_merge_factor: 2.0  # a cluster 4x smaller than a neighbour within this times the tolerance joins it (0: never)
  merge_container_pieces: true  # a container's near wall and inner far wall, two clusters whose rims close into one ring, are one object
  min_stack_step_m: 0.02  # an object standing on another's flat top and rising at least this above it is split off (0: never)
max_up_angle_deg: 70.0  # unknown camera pose: the support plane's normal is within this angle of the image's up direction
pipeline:  # how a frame is run
  threads: 1  # threads a frame runs on, the caller's included (0: every core); the result does not depend on it
tracker:  # multi-object tracker
  acceleration_noise_m_per_s2: 0.2  # white-noise acceleration of the objects
  measurement_noise_m: 0.01  # position noise of a detection
  measurement_noise_per_extent: 0.1  # extra position noise per metre of the detection's largest extent
  initial_speed_sigma_m_per_s: 0.1  # velocity uncertainty of a new track
  odometry_translation_noise_m: 0.005  # odometry position noise per frame
  odometry_rotation_noise_deg: 0.3  # odometry heading noise per frame
  gate_chi2: 16.0  # squared Mahalanobis distance beyond which a detection never joins a track
  max_association_distance_m: 0.15  # distance beyond which a detection never joins a track
  extent_weight: 0.3  # association cost per 5 cm of extent difference (of a detection cut by the image border: where it is larger)
  lost_frame_cost: 1.0  # association cost per frame (up to 10) a track went undetected in view (not out of view)
  extent_smoothing: 0.3  # weight of a new extent in the track's smoothed extent
  coasting_velocity_decay: 0.5  # a coasting track's velocity shrinks by this factor per frame (objects on tables stop)
  correct_odometry: true  # align the established tracks to their detections each frame (static objects as landmarks)
  max_correction_m: 0.05  # largest shift of that alignment
  max_correction_deg: 3.0  # largest turn of that alignment
  confirm_hits: 1  # hits that confirm a tentative track
  max_tentative_misses: 0  # misses after which a tentative track is dropped (more than this)
  max_misses: 10  # frames in view a confirmed track coasts without detections before it is dropped
  max_unseen_frames: 600  # frames out of the camera's view a track is kept
  memory_frames: 600  # frames a confirmed track is remembered where it stood after it was dropped (0: never)
  memory_distance_m: 0.05  # a new detection within this distance of a remembered track's footprint takes its identity (and only one as near may take a track undetected for max_misses / 2 frames)
  frame_period_s: 0.1  # time step when frames carry no time
grasping:  # grasp planner
  num_side_samples: 36  # side grasps: pre-grasp poses on the ellipse around the object, equal angular steps
  pre_grasp_distance_m: 0.1  # side: pre-grasp this far outside the object along the approach; top: this far above the sample
  side_grasp_depth_m: 0.02  # side grasps: the finger tips reach this far past the object's centre, at most to its far side (a cylinder held at its widest line between the pads, not at the tips)
  side_height_padding_m: 0.03  # side grasp height above the surface: half the gripper height plus this
  side_min_height_above_grasp_m: 0.01  # side grasps need the object's top this far above the grasp height
  top_band_m: 0.02  # top samples: object points within this below its highest point...
  top_voxel_m: 0.01  # ...one sample per voxel of this size
  top_grasp_depth_m: 0.02  # top grasps close the finger tips this far below the sample (at most half its height)
  top_pitch_deg: 45.0  # top grasps: the gripper pitched down by this
  top_max_yaw_clamp_deg: 20.0  # top grasps whose ridge lies beyond the arm's yaw range are turned to its limit, by at most this (further, the pads meet the object's faces at a slant and squeeze it out in physics)
  object_voxel_m: 0.005  # the object's points are thinned to this grid for the kd-tree
  cone_opening_deg: 30.0  # alpha: opening angle of the forearm collision cone
  obstacle_min_height_m: 0.02  # points this high above the plane or higher are obstacles (objects always are)...
  obstacle_max_height_m: 0.6  # ...up to this height
  target_margin_m: 0.03  # unlabelled points this close to the target's box count as the target's
  collision_cell_m: 0.01  # cell size of the 2D obstacle grid
  lift_m: 0.1  # waypoint: lift the grasped object this far
  reach_waypoints: 3  # intermediate waypoints on the line from the rest pose to the pre-grasp
  weight_centre: 1.0  # ranking weight: distance of the grasp to the object centre
  weight_width: 1.0  # ranking weight: object width against the gripper's preferred width
  weight_orientation: 1.0  # ranking weight: angle between the approach and the line from the shoulder
  weight_distance: 1.0  # ranking weight: distance from the shoulder
  side_bias: 1.2  # side grasp scores are scaled by this in the side/top choice (side grasps are faster)
