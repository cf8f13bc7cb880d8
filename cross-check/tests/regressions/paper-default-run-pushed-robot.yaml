description: "hola cross-check (default run, seed 1): Violation of engine `paper` for robot r1 (mechanism per-robot), shrunk from pushed seed 703214748 by: H - 1, cut the plan's last step, remove obstacle (1, 1), cut column 0. 2x3 grid, 0 obstacles, 3 robots, T = 2, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (0,0)"
seed: 703214748
instance:
  map:
    dimensions: [2, 3]
    obstacles: []
  agents:
  - {name: r0, start: [1, 2], goal: [1, 1]}
  - {name: r1, start: [1, 0], goal: [1, 0]}
  - {name: r2, start: [0, 2], goal: [1, 2]}
plan:
  statistics: {cost: 4, makespan: 2}
  schedule:
    r0: [{x: 1, y: 2, t: 0}, {x: 1, y: 2, t: 1}, {x: 1, y: 1, t: 2}]
    r1: [{x: 1, y: 0, t: 0}]
    r2: [{x: 0, y: 2, t: 0}, {x: 0, y: 2, t: 1}, {x: 1, y: 2, t: 2}]
schedule:
  description: per-robot
  horizons:
    r0: [2, 3]
    r1: [2, 3]
    r2: [3, 4]
forbidden: [{x: 0, y: 0}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r1]
