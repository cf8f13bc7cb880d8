description: "cross-check: Violation of engine `paper` for robot r1 (mechanism per-robot+window+parked+obstacle-zone), shrunk from announce seed 471867306 by: H - 1, H - 1, H - 1, drop forbidden cell (2, 1), unbound the window of (2, 2), narrow a window (end), narrow a window (end), narrow a window (end), remove obstacle (2, 1), cut column 3, r0 announced one step ahead, r1 announced one step ahead, r2 announced one step less, r2 announced one step less, r2 announced one step less. 3x3 grid, 1 obstacles, 3 robots, T = 2, H = 2, schedule per-robot, sensor von-neumann, co-observation, forbidden (2,2) (obstacle), (0,2) in [2,2]"
seed: 471867306
instance:
  map:
    dimensions: [3, 3]
    obstacles: [[2, 2]]
  agents:
  - {name: r0, start: [0, 2], goal: [1, 1]}
  - {name: r1, start: [1, 2], goal: [1, 2]}
  - {name: r2, start: [0, 0], goal: [0, 1]}
plan:
  statistics: {cost: 4, makespan: 2}
  schedule:
    r0: [{x: 0, y: 2, t: 0}, {x: 0, y: 1, t: 1}, {x: 1, y: 1, t: 2}]
    r1: [{x: 1, y: 2, t: 0}]
    r2: [{x: 0, y: 0, t: 0}, {x: 0, y: 0, t: 1}, {x: 0, y: 1, t: 2}]
schedule:
  description: per-robot
  horizons:
    r0: [2, 3]
    r1: [2, 3]
    r2: [3, 3]
forbidden: [{x: 2, y: 2}, {x: 0, y: 2, from: 2, until: 2}]
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [r1]
