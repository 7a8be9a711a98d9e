# Everything an observer can know about one simulation cycle, published by the
# referee once per cycle on /psp/world_state.
#
# World frame (every position, velocity and angle below): metres, metres per
# cycle, radians; origin at the centre spot; +x toward the right-hand goal, the
# goal the left team (the learning team) attacks; +y to the left when facing +x;
# angles counter-clockwise, heading 0 faces +x. One cycle = 100 ms of simulated time.

# Play modes (after rcssserver). A mode ending in _LEFT or _RIGHT names the side
# that takes the restart or, for the GOAL modes, the side that scored.
uint8 BEFORE_KICK_OFF=0
uint8 KICK_OFF_LEFT=1
uint8 KICK_OFF_RIGHT=2
uint8 PLAY_ON=3
uint8 KICK_IN_LEFT=4
uint8 KICK_IN_RIGHT=5
uint8 CORNER_KICK_LEFT=6
uint8 CORNER_KICK_RIGHT=7
uint8 GOAL_KICK_LEFT=8
uint8 GOAL_KICK_RIGHT=9
uint8 GOAL_LEFT=10
uint8 GOAL_RIGHT=11
uint8 TIME_OVER=12

int16 BALL_OWNER_NONE=-1  # ball_owner value when nobody has touched the ball yet

std_msgs/Header header  # stamp = simulated time of this cycle (not wall clock); frame_id unused
uint32 cycle            # simulation cycle number, 0 at kick-off of the match
uint8 play_mode         # one of the play-mode constants above
uint32 mode_cycle       # cycle at which the current play mode started
uint16 score_left       # goals scored by the left team
uint16 score_right      # goals scored by the right team
float64 sim_time        # simulated seconds since kick-off (cycle * 0.1)
BallState ball          # ball position (metres) and velocity (metres per cycle)
int16 ball_owner        # player index of the last player to touch the ball, 0..21, or BALL_OWNER_NONE
PlayerState[22] players # all players; index = side * 11 + unum - 1 (0..10 left unum 1..11, 11..21 right)
float64 reward          # global reward of the transition that produced this cycle, for the left team
