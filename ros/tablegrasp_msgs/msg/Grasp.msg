# One feasible grasp, base frame. Gripper frame: x approach, y closing axis.
geometry_msgs/Pose pose
geometry_msgs/Pose pre_grasp
float64 width_m                # object width across the closing axis
float64 score                  # ranking score in [0, 1]
string type                    # side or top
string arm                     # left or right
NamedPose[] waypoints          # the motion primitive, rest pose to retreat
