# The whole view graph (latched on `view_graph`). Node poses are in header.frame_id (map).
std_msgs/Header header
ViewGraphNode[] nodes
ViewGraphEdge[] edges
