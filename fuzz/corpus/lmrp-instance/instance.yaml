map:
  dimensions: [4, 3]
  obstacles:
  - [1, 1]
agents:
- name: a
  start: [0, 0]
  goal: [3, 0]
- name: b
  start: [0, 2]
  goal: [3, 2]
