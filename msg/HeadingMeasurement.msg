# Δω (eq. 16, sign of the notes): the change of recording heading φ_r,to − φ_r,from, with its variance.
int32 from
int32 to
float64 delta_rad
float64 variance_rad2
