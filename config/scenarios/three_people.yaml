# Benchmark scene (issue 3 speed requirement): a furnished room with three people in
# front of the robot: one walking past, one pointing, one showing an object. Also a
# handy lockstep test case. Format: docs/sim.md.
name: three_people
seed: 41
duration_s: 20
room:
  walls:
    - {from_m: [-2, -3], to_m: [6, -3]}
    - {from_m: [6, -3], to_m: [6, 3]}
    - {from_m: [6, 3], to_m: [-2, 3]}
    - {from_m: [-2, 3], to_m: [-2, -3]}
  tables:
    - {centre_m: [3.5, 2.0], size_m: [1.2, 0.7]}
  chairs:
    - {centre_m: [3.5, 1.35], yaw_rad: 1.5708}
  shelves:
    - {centre_m: [5.0, -2.75], size_m: [1.0, 0.4, 1.8]}
targets:
  - {name: shelf, position_m: [5.0, -2.75, 1.5]}
  - {name: floor, position_m: [1.0, -1.5, 0.0]}
objects:
  - {name: cornflakes, shape: box, size_m: [0.07, 0.19, 0.28], colour_rgb: [220, 160, 30]}
robot:
  start_m: [0, 0]
people:
  - name: walker
    height_m: 1.82
    shirt_rgb: [40, 120, 60]
    start_m: [5.5, 2.5]
    script:
      - walk: {to_m: [[1.5, -2.5], [5.5, -1.0], [5.5, 2.5]], speed_m_s: 1.0}
      - walk: {to_m: [[1.5, -2.5]], speed_m_s: 1.0}
  - name: pointer
    height_m: 1.70
    shirt_rgb: [180, 40, 50]
    start_m: [2.0, 0.6]
    start_yaw_rad: 3.1416
    script:
      - point: {target: floor}
      - stand: {duration_s: 1}
      - point: {target: shelf}
      - stand: {duration_s: 1}
      - point: {target: floor}
      - stand: {duration_s: 1}
      - point: {target: shelf}
  - name: shower
    height_m: 1.58
    shirt_rgb: [220, 220, 80]
    start_m: [1.6, -0.5]
    start_yaw_rad: 3.1416
    script:
      - show: {object: cornflakes, duration_s: 6}
      - stand: {duration_s: 1}
      - show: {object: cornflakes, duration_s: 6}
