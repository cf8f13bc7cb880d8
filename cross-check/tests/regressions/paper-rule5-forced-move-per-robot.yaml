description: "cross-check: Violation of engine `paper` for robot r2 (mechanism per-robot), shrunk from announce seed 214780890 by: drop robot r1, H - 1, H - 1, cut the plan's last step, H - 1, H - 1, H - 1, drop forbidden cell (2, 0), cut column 3, cut column 2, r0 announced one step ahead, r1 announced one step less, r2 announced one step ahead. 2x3 grid, 0 obstacles, 3 robots, T = 2, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (1,2)"
seed: 214780890
instance:
  map:
    dimensions: [2, 3]
    obstacles: []
  agents:
  - {name: r0, start: [0, 0], goal: [0, 1]}
  - {name: r1, start: [1, 0], goal: [0, 0]}
  - {name: r2, start: [0, 2], goal: [0, 2]}
plan:
  statistics: {cost: 4, makespan: 2}
  schedule:
    r0: [{x: 0, y: 0, t: 0}, {x: 0, y: 0, t: 1}, {x: 0, y: 1, t: 2}]
    r1: [{x: 1, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 0, y: 0, t: 2}]
    r2: [{x: 0, y: 2, t: 0}]
schedule:
  description: per-robot
  horizons:
    r0: [2, 3]
    r1: [3, 3]
    r2: [2, 3]
forbidden: [{x: 1, y: 2}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r2]
