# An undirected edge {a, b} (a < b) of the view graph.
uint8 TRAVERSABLE=0
uint8 NON_TRAVERSABLE=1
int32 a
int32 b
uint8 kind
# Number of measurements (pose relations, triplets through it, headings) recorded along the edge.
int32 measurements
