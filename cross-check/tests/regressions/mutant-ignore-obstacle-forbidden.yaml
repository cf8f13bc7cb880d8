description: "cross-check: Violation of engine `mutant-ignore-obstacle-forbidden` for robot r0 (mechanism per-robot+obstacle-zone), shrunk from random seed 255793951 by: drop robot r0, drop robot r2, cut the plan's last step, cut the plan's last step, cut the plan's last step, cut the plan's last step, cut the plan's last step, H - 1, H - 1, H - 1, H - 1, cut column 0, cut column 2, cut row 5, sensor von-neumann, schedule (1,2), schedule (2,2), H - 1, r1 announced one step ahead, r0 waits at its start, H - 1, cut the plan's last step, cut row 4. 2x4 grid, 1 obstacles, 2 robots, T = 1, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (1,3) (obstacle)"
seed: 255793951
instance:
  map:
    dimensions: [2, 4]
    obstacles: [[1, 3]]
  agents:
  - {name: r0, start: [0, 3], goal: [0, 3]}
  - {name: r1, start: [0, 0], goal: [0, 1]}
plan:
  statistics: {cost: 1, makespan: 1}
  schedule:
    r0: [{x: 0, y: 3, t: 0}]
    r1: [{x: 0, y: 0, t: 0}, {x: 0, y: 1, t: 1}]
schedule:
  description: per-robot
  horizons:
    r0: [3, 3]
    r1: [2, 3]
forbidden: [{x: 1, y: 3}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r0]
