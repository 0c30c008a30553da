# A triplet (i, j, k) (eq. 10): the positions of nodes j and k in the frame of node i, measured by a
# relative path integrator reset at i, with the row-major 4×4 joint covariance of (x_j, y_j, x_k, y_k)
# (cross-covariance included). k == i is a go-and-return triplet {i, j, i}.
int32 i
int32 j
int32 k
float64[2] x_j
float64[2] x_k
float64[16] covariance
