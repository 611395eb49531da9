# A waypoint of a grasp's motion: start, reach, pre_grasp, pre_grasp_pitched, grasp, close, lift, retreat.
string name
geometry_msgs/Pose pose        # gripper frame (x approach, y closing)
float64 opening_m              # gripper opening at this waypoint
