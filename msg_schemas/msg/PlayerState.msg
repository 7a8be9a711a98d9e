# One player in the world frame of WorldState.msg (origin at the centre spot,
# +x toward the goal the left team attacks, +y to the left when facing +x,
# angles counter-clockwise, heading 0 faces +x).

uint8 SIDE_LEFT=0   # the learning team: starts on the left half, attacks +x
uint8 SIDE_RIGHT=1  # the opponent team: attacks -x

uint8 side       # team, one of SIDE_*
uint8 unum       # uniform number, 1..11
float64 x        # position x, metres
float64 y        # position y, metres
float64 vx       # velocity x, metres per cycle (one cycle = 100 ms)
float64 vy       # velocity y, metres per cycle
float64 heading  # body direction, radians, counter-clockwise, 0 faces +x
