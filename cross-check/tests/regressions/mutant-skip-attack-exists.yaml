description: "cross-check: Violation of engine `mutant-skip-attack-exists` for robot r1 (mechanism per-robot+window+parked), shrunk from parked seed 372228999 by: drop robot r2, H - 1, cut the plan's last step, H - 1, H - 1, drop the plan's first step, drop forbidden cell (2, 0), drop forbidden cell (4, 4), remove obstacle (0, 4), remove obstacle (2, 4), remove obstacle (4, 4), cut row 0, cut row 0, cut row 0, cut row 0, schedule (1,2), schedule (2,2), r0 announced one step ahead, cut the plan's last step. 5x2 grid, 0 obstacles, 2 robots, T = 1, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (0,1) from 1"
seed: 372228999
instance:
  map:
    dimensions: [5, 2]
    obstacles: []
  agents:
  - {name: r0, start: [4, 1], goal: [3, 1]}
  - {name: r1, start: [0, 1], goal: [1, 1]}
plan:
  statistics: {cost: 2, makespan: 1}
  schedule:
    r0: [{x: 4, y: 1, t: 0}, {x: 3, y: 1, t: 1}]
    r1: [{x: 0, y: 1, t: 0}, {x: 1, y: 1, t: 1}]
schedule:
  description: per-robot
  horizons:
    r0: [2, 3]
    r1: [3, 3]
forbidden: [{x: 0, y: 1, from: 1}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r1]
