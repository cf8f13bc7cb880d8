instance:
  map:
    dimensions: [4, 2]
    obstacles: [[1, 1]]
  agents:
  - {name: r0, start: [0, 0], goal: [3, 0]}
  - {name: r1, start: [3, 1], goal: [0, 1]}
plan:
  statistics: {cost: 9, makespan: 6}
  schedule:
    r0: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 2, y: 0, t: 2}, {x: 3, y: 0, t: 3}]
    r1: [{x: 3, y: 1, t: 0}, {x: 2, y: 1, t: 1}, {x: 2, y: 1, t: 2}, {x: 2, y: 0, t: 3}, {x: 1, y: 0, t: 4}, {x: 0, y: 0, t: 5}, {x: 0, y: 1, t: 6}]
schedule:
  description: "(1,1)"
  horizons:
    r0: [2, 3, 4, 5, 6, 7]
    r1: [2, 3, 4, 5, 6, 7]
forbidden: [{x: 1, y: 1}]
sensor: von-neumann
horizon: 6
detection: co-observation
