std_msgs/Header header
ObjectGrasps[] objects
