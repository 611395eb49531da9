# One tracked object hypothesis, base frame at the header's stamp.
int32 id
string status                  # tentative, confirmed or coasting
geometry_msgs/Point position
geometry_msgs/Vector3 velocity # m/s
geometry_msgs/Vector3 extent   # smoothed box size along major axis, minor axis, up (m)
int32 object                   # the object of this frame that updated it, -1 none
