description: corridor with one opened obstacle
seed: 7
instance:
  map: {dimensions: [3, 2], obstacles: [[2, 1]]}
  agents:
  - {name: a, start: [0, 0], goal: [2, 0]}
  - {name: b, start: [0, 1], goal: [0, 1]}
plan:
  schedule:
    a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 2, y: 0, t: 2}]
    b: [{x: 0, y: 1, t: 0}]
schedule: (1,1)
forbidden:
- {x: 2, y: 1, from: 1}
sensor: von-neumann
horizon: 3
detection: co-observation
attackers: [a]
