# The grasps for one object, best first.
int32 object_id
int32 track_id                 # -1 none
string reason                  # why there is no grasp (empty when there is one)
Grasp[] grasps
