# Pointing experiment like the paper's Fig. 4 (Sec. IV-A): a person stands 2 m in front
# of the robot and performs 24 pointing gestures to 20 targets (four of them twice),
# never the same target twice in a row. Targets at 0, 0.8, 1.5 and 2 m height, at least
# 0.5 m apart, on the floor, low furniture and the walls. Preparation/hold/retraction
# durations are drawn per gesture; pointing_error_deg is the eye-target error sd.
# Format: docs/sim.md.
name: pointing_lab
seed: 11
duration_s: 125
light: {direction: [0.2, -0.3, -1.0], ambient: 0.5, diffuse: 0.5}
room:
  walls:
    - {from_m: [-1.5, -2.8], to_m: [4.5, -2.8], colour_rgb: [215, 215, 205]}
    - {from_m: [4.5, -2.8], to_m: [4.5, 2.8], colour_rgb: [215, 215, 205]}
    - {from_m: [4.5, 2.8], to_m: [-1.5, 2.8], colour_rgb: [215, 215, 205]}
    - {from_m: [-1.5, 2.8], to_m: [-1.5, -2.8], colour_rgb: [215, 215, 205]}
  boxes:
    - {name: low_cupboard_left, centre_m: [1.4, 2.55, 0.39], size_m: [0.8, 0.4, 0.78]}
    - {name: low_cupboard_right, centre_m: [1.8, -2.55, 0.39], size_m: [0.8, 0.4, 0.78]}
    - {name: sideboard, centre_m: [-1.25, 1.2, 0.39], size_m: [0.4, 0.8, 0.78]}
    - {name: sideboard2, centre_m: [-1.25, -0.9, 0.39], size_m: [0.4, 0.8, 0.78]}
    - {name: stool, centre_m: [0.2, 2.55, 0.39], size_m: [0.4, 0.4, 0.78]}
targets:
  - {name: t00_0, position_m: [0.6, 1.3, 0.0]}
  - {name: t00_1, position_m: [1.0, -1.5, 0.0]}
  - {name: t00_2, position_m: [-0.6, 2.0, 0.0]}
  - {name: t00_3, position_m: [2.6, -2.0, 0.0]}
  - {name: t00_4, position_m: [-0.8, -1.8, 0.0]}
  - {name: t08_0, position_m: [-1.4, 1.2, 0.8]}
  - {name: t08_1, position_m: [1.4, 2.7, 0.8]}
  - {name: t08_2, position_m: [-1.4, -0.9, 0.8]}
  - {name: t08_3, position_m: [1.8, -2.7, 0.8]}
  - {name: t08_4, position_m: [0.2, 2.7, 0.8]}
  - {name: t15_0, position_m: [-1.45, 0.2, 1.5]}
  - {name: t15_1, position_m: [0.6, 2.75, 1.5]}
  - {name: t15_2, position_m: [-0.6, -2.75, 1.5]}
  - {name: t15_3, position_m: [3.0, 2.75, 1.5]}
  - {name: t15_4, position_m: [-1.45, -2.0, 1.5]}
  - {name: t20_0, position_m: [-1.45, 1.8, 2.0]}
  - {name: t20_1, position_m: [2.2, 2.75, 2.0]}
  - {name: t20_2, position_m: [0.8, -2.75, 2.0]}
  - {name: t20_3, position_m: [-1.45, -0.7, 2.0]}
  - {name: t20_4, position_m: [3.4, -2.75, 2.0]}
robot:
  start_m: [0, 0]
people:
  - name: subject
    height_m: 1.76
    pointing_error_deg: 8   # per-axis sd; mean angular error ~1.25 x that = 10 deg (paper Table I: 10.1)
    shirt_rgb: [50, 80, 170]
    start_m: [2.0, 0.0]
    start_yaw_rad: 3.14159265
    script:
      - stand: {duration_s: 1.5}
      - point: {target: t20_2}
      - stand: {duration_s: 1.0}
      - point: {target: t20_4}
      - stand: {duration_s: 1.0}
      - point: {target: t15_0}
      - stand: {duration_s: 1.0}
      - point: {target: t15_4}
      - stand: {duration_s: 1.0}
      - point: {target: t08_0}
      - stand: {duration_s: 1.0}
      - point: {target: t20_3}
      - stand: {duration_s: 1.0}
      - point: {target: t20_1}
      - stand: {duration_s: 1.0}
      - point: {target: t15_1}
      - stand: {duration_s: 1.0}
      - point: {target: t00_4}
      - stand: {duration_s: 1.0}
      - point: {target: t08_3}
      - stand: {duration_s: 1.0}
      - point: {target: t08_1}
      - stand: {duration_s: 1.0}
      - point: {target: t00_0}
      - stand: {duration_s: 1.0}
      - point: {target: t15_3}
      - stand: {duration_s: 1.0}
      - point: {target: t00_1}
      - stand: {duration_s: 1.0}
      - point: {target: t00_2}
      - stand: {duration_s: 1.0}
      - point: {target: t20_0}
      - stand: {duration_s: 1.0}
      - point: {target: t15_2}
      - stand: {duration_s: 1.0}
      - point: {target: t00_3}
      - stand: {duration_s: 1.0}
      - point: {target: t08_4}
      - stand: {duration_s: 1.0}
      - point: {target: t08_2}
      - stand: {duration_s: 1.0}
      - point: {target: t15_4}
      - stand: {duration_s: 1.0}
      - point: {target: t00_4}
      - stand: {duration_s: 1.0}
      - point: {target: t20_1}
      - stand: {duration_s: 1.0}
      - point: {target: t20_2}
      - stand: {duration_s: 1.0}
