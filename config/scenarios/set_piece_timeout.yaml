name: set_piece_timeout
description: A kick-in nobody takes is dropped (play_on) after set_piece_timeout_cycles.
sim: {rules: {set_piece_timeout_cycles: 10}}
play_mode: kick_in_left
ball: {pos: [0.0, 34.0]}
cycles: 12
expect:
  modes: [kick_in_left, play_on]
  final_mode: play_on
