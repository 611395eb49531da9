# One object standing on the support surface, base frame.
int32 id                       # this frame's object id (its value in the label image)
int32 track_id                 # the track it updated, -1 none
geometry_msgs/Pose pose        # the object's box: centre, x the major axis, z the plane normal
geometry_msgs/Vector3 size     # box size along major axis, minor axis, up (m)
geometry_msgs/Point centroid   # mean of its points
float32 height_m               # top of the object above the plane
float32 base_m                 # its bottom above the plane: 0, or the top of the object it stands on
int32 num_points
int32 surface                  # the support surface it stands on: an index into ObjectArray.surfaces (0: ~table)
