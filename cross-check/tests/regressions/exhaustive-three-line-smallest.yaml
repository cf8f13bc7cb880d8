description: "hola cross-check --exhaustive three-line: the smallest violation of `paper` (fewest robots, then cells, then T; mechanism per-robot): r0 certified, true attack at s = 0. 2x3 grid, 0 obstacles, 3 robots, T = 2, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (1,0)"
seed: 0
instance:
  map:
    dimensions: [2, 3]
    obstacles: []
  agents:
  - {name: r0, start: [0, 0], goal: [0, 0]}
  - {name: r1, start: [0, 1], goal: [0, 1]}
  - {name: r2, start: [1, 1], goal: [0, 2]}
plan:
  statistics: {cost: 4, makespan: 2}
  schedule:
    r0: [{x: 0, y: 0, t: 0}]
    r1: [{x: 0, y: 1, t: 0}, {x: 0, y: 2, t: 1}, {x: 0, y: 1, t: 2}]
    r2: [{x: 1, y: 1, t: 0}, {x: 1, y: 2, t: 1}, {x: 0, y: 2, t: 2}]
schedule:
  description: per-robot
  horizons:
    r0: [2, 3]
    r1: [2, 3]
    r2: [3, 3]
forbidden: [{x: 1, y: 0}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r0]
