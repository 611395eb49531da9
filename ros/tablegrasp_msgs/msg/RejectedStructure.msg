# A structure among the object candidates that is no object (a wall, a cupboard, a person), base frame.
string reason                  # why it is no object
int32 num_points               # of its points in the search space
geometry_msgs/Point centroid   # mean of those points
