std_msgs/Header header
Object[] objects
Table[] surfaces               # every support surface found, the primary (~table) first; more with support_plane.max_surfaces > 1
RejectedStructure[] rejected   # structures that are no objects, and why (as the result JSON's "rejected")
