# One cycle of commands for a whole team, published by the opponent brain on
# /psp/right/command. commands[i] is the command of uniform number i + 1.

uint32 cycle                # the WorldState.cycle these commands answer
uint8 side                  # team, PlayerState.SIDE_LEFT or PlayerState.SIDE_RIGHT
PlayerCommand[11] commands  # index i = uniform number i + 1; each repeats cycle and side
