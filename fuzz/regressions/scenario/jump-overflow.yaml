instance:
  map: {dimensions: [3, 2], obstacles: []}
  agents:
  - {name: a, start: [0, 0], goal: [2, 0]}
  - {name: b, start: [0, 1], goal: [0, 1]}
plan:
  schedule:
    a: [{x: 9223372036854775807, y: 0, t: 0}, {x: -1, y: 0, t: 1}, {x: 2, y: 0, t: 2}]
schedule: {horizons: {a: [2, 3, 4], b: [3, 3, 4]}}
forbidden: