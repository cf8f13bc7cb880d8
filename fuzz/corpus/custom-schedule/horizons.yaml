# per robot, h_i(s) for s = 0, 1, ...
description: synthesized
horizons:
  agent0: [2, 3, 4, 5]
  agent1: [6, 6, 6, 6]
