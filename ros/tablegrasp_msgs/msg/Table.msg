# The support surface of one frame, in the base frame (header.frame_id).
std_msgs/Header header
bool found
string reason                  # why no surface was found (empty when found)
geometry_msgs/Vector3 normal   # plane: normal . p + offset = 0, normal up
float64 offset
float64 height_m               # height of the plane under its inliers' centroid
geometry_msgs/Point[] hull     # convex hull on the plane, counter-clockwise from above
uint8[] hull_edge_open         # per hull edge (hull[i] -> hull[i+1]): 1 where the surface was not seen to end
int32 num_inliers
