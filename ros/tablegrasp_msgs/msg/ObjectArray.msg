std_msgs/Header header
Object[] objects
RejectedStructure[] rejected   # structures that are no objects, and why (as the result JSON's "rejected")
