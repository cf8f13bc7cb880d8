description: "hola cross-check (default run, seed 1): Violation of engine `paper` for robot r1 (mechanism per-robot+window+parked), shrunk from pushed seed 683032066 by: cut row 0, r2 announced one step ahead, r3 announced one step less. 4x2 grid, 0 obstacles, 4 robots, T = 2, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (0,0), (2,0) in [2,2]"
seed: 683032066
instance:
  map:
    dimensions: [4, 2]
    obstacles: []
  agents:
  - {name: r0, start: [1, 1], goal: [1, 1]}
  - {name: r1, start: [0, 1], goal: [0, 1]}
  - {name: r2, start: [2, 0], goal: [1, 0]}
  - {name: r3, start: [3, 0], goal: [2, 1]}
plan:
  statistics: {cost: 6, makespan: 2}
  schedule:
    r0: [{x: 1, y: 1, t: 0}, {x: 2, y: 1, t: 1}, {x: 1, y: 1, t: 2}]
    r1: [{x: 0, y: 1, t: 0}]
    r2: [{x: 2, y: 0, t: 0}, {x: 2, y: 0, t: 1}, {x: 1, y: 0, t: 2}]
    r3: [{x: 3, y: 0, t: 0}, {x: 3, y: 1, t: 1}, {x: 2, y: 1, t: 2}]
schedule:
  description: per-robot
  horizons:
    r0: [2, 3]
    r1: [2, 3]
    r2: [2, 3]
    r3: [3, 3]
forbidden: [{x: 0, y: 0}, {x: 2, y: 0, from: 2, until: 2}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r1]
