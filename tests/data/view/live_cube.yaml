# The live view's tests (tests/CMakeLists.txt, view.*_live): Fig. 12's cube under law (19),
# 12 s in realtime at 100 Hz, so that a page started with the run watches it for a while.
name: view-live-cube
formation:
  dimension: 3
  positions:
    - [0, 0, 0]
    - [0, 0, 1]
    - [0, 1, 0]
    - [0, 1, 1]
    - [1, 0, 0]
    - [1, 0, 1]
    - [1, 1, 0]
    - [1, 1, 1]
  # 12 cube edges plus the body diagonal 0-7 (a cube alone has rank 18 < 3n - 4 = 20)
  edges: [[0, 1], [0, 2], [0, 4], [1, 3], [1, 5], [2, 3], [2, 6], [3, 7], [4, 5], [4, 6],
          [5, 7], [6, 7], [0, 7]]
control: {law: frameless, gain: 1.0}
initial:
  positions: {random: {seed: 12, spread: 2.0}}
  orientations: {random: {seed: 13, max_angle_deg: 80}}
integration: {dt: 0.01, duration: 12.0}
runtime: {mode: realtime, rate_hz: 100}
