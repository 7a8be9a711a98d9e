# One player's command for one cycle (one command per player per cycle).
# Published by each player of the left team on /psp/left/player_N/command and
# carried inside TeamCommand.msg for the opponent. Values are not validated by
# the transport: the referee clamps and rejects them.

uint8 KIND_NONE=0  # do nothing this cycle
uint8 KIND_DASH=1  # accelerate: power and direction below
uint8 KIND_TURN=2  # rotate the body: direction is the turn moment
uint8 KIND_KICK=3  # kick the ball if kickable: power and direction below

uint32 cycle       # the WorldState.cycle this command answers
uint8 side         # team, PlayerState.SIDE_LEFT or PlayerState.SIDE_RIGHT
uint8 unum         # uniform number, 1..11
uint8 kind         # one of KIND_*
float64 power      # dash: -100..100 (negative = backwards); kick: 0..100; unused otherwise
float64 direction  # dash/kick: radians relative to the body, counter-clockwise; turn: the turn moment, radians in -pi..pi
