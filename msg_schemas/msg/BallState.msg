# The ball in the world frame of WorldState.msg (origin at the centre spot,
# +x toward the goal the left team attacks, +y to the left when facing +x).

float64 x   # position x, metres
float64 y   # position y, metres
float64 vx  # velocity x, metres per cycle (one cycle = 100 ms)
float64 vy  # velocity y, metres per cycle
