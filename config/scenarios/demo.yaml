# Default demo (README): Alice enters through the door, walks up to the robot, turns to
# it, points at the picture on the wall to her left (50 deg from her facing direction),
# shows a cornflakes box and leaves; Bob passes by behind her. (Targets straight behind
# the robot, which she would point at along the camera's axis, and targets behind her
# shoulder, where the arm crosses her face, are not found yet: docs/eval/pointing.md.)
# Units: metres, seconds, radians (degrees in comments only). World frame: x, y on the
# floor, z up; the robot starts at the origin looking along +x.
# Format: docs/sim.md.
name: demo
seed: 1
duration_s: 30   # Alice vanishes at ~23.4 s; her verified track coasts 3 s before "lost"
light: {direction: [-0.3, 0.2, -1.0], ambient: 0.45, diffuse: 0.55}
room:
  floor: {colour_rgb: [130, 110, 90], reflectivity: 0.3}
  walls:
    - {from_m: [-2, -3], to_m: [-1.5, -3]}
    - {from_m: [-0.6, -3], to_m: [6, -3]}          # door gap x in [-1.5, -0.6]
    - {from_m: [6, -3], to_m: [6, 2.0]}
    - {from_m: [6, 2.9], to_m: [6, 3]}             # door gap y in [2.0, 2.9]
    - {from_m: [6, 3], to_m: [-2, 3]}
    - {from_m: [-2, 3], to_m: [-2, -3]}
  tables:
    - {name: table, centre_m: [3.5, 2.0], size_m: [1.2, 0.7], height_m: 0.75}
  chairs:
    - {name: chair, centre_m: [3.5, 1.35], yaw_rad: 1.5708}
  shelves:
    - {name: shelf, centre_m: [5.0, -2.75], size_m: [1.0, 0.4, 1.8], levels: 4}
  boxes:
    - {name: sideboard, centre_m: [-1.6, 1.5, 0.45], size_m: [0.6, 1.4, 0.9], colour_rgb: [90, 70, 60]}
targets:
  - {name: shelf_top, position_m: [5.0, -2.75, 1.5]}
  - {name: picture, position_m: [0.0, -2.95, 1.5]}     # on the wall y = -3, right of the robot
  - {name: table, position_m: [3.5, 2.0, 0.8]}
  - {name: floor_spot, position_m: [3.0, -1.2, 0.0]}
  - {name: wall_high, position_m: [5.95, 0.5, 2.0]}
  - {name: sideboard, position_m: [-1.5, 1.3, 0.9]}
objects:
  - {name: cornflakes, shape: box, size_m: [0.07, 0.19, 0.28], colour_rgb: [220, 160, 30], reflectivity: 0.6}   # texture: config/objects/cornflakes.png
  - {name: cola, shape: cylinder, size_m: [0.066, 0.066, 0.12], colour_rgb: [200, 30, 30], rest_m: [3.3, 2.1, 0.81]}
robot:
  start_m: [0, 0]
  start_yaw_rad: 0
  odometry_drift: 0.01
people:
  - name: alice
    height_m: 1.68
    girth_scale: 0.95
    shirt_rgb: [180, 40, 50]
    trousers_rgb: [40, 50, 90]
    hair_rgb: [70, 50, 30]
    pointing_error_deg: 5
    start_m: [6.6, 2.45]
    start_yaw_rad: 3.1416
    enter_s: 0.5
    script:
      - walk: {to_m: [[5.0, 2.45], [2.0, 0.3]], speed_m_s: 1.0}
      - turn_to_robot: {duration_s: 1.0}
      - stand: {duration_s: 2.0}
      - point: {target: picture}
      - stand: {duration_s: 1.0}
      - show: {object: cornflakes, duration_s: 5.0}
      - stand: {duration_s: 1.0}
      - leave: {to_m: [[5.0, 2.45], [6.7, 2.45]], speed_m_s: 1.1}
  - name: bob
    height_m: 1.86
    girth_scale: 1.1
    shirt_rgb: [40, 120, 60]
    trousers_rgb: [60, 60, 60]
    hair_rgb: [20, 20, 20]
    start_m: [6.6, 2.45]
    start_yaw_rad: 3.1416
    enter_s: 9.0
    script:
      - walk: {to_m: [[5.0, 2.45], [3.2, -1.6], [-1.05, -2.4]], speed_m_s: 1.2}
      - leave: {to_m: [[-1.05, -3.7]], speed_m_s: 1.2}
