statistics:
  cost: 6
  makespan: 3
schedule:
  a:
    - x: 0
      y: 0
      t: 0
    - x: 1
      y: 0
      t: 1
    - x: 2
      y: 0
      t: 2
    - x: 3
      y: 0
      t: 3
  b:
    - x: 0
      y: 2
      t: 0
    - x: 1
      y: 2
      t: 1
    - x: 2
      y: 2
      t: 2
    - x: 3
      y: 2
      t: 3
