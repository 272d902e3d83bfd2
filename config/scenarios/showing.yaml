# Showing gestures (paper Sec. III-E): a person 1.5 m in front of the robot shows three
# objects in turn, each held in front of the torso towards the robot. Format: docs/sim.md.
name: showing
seed: 21
duration_s: 26
light: {direction: [-0.2, 0.4, -1.0], ambient: 0.4, diffuse: 0.6}
room:
  walls:
    - {from_m: [-1.5, -2.5], to_m: [4, -2.5]}
    - {from_m: [4, -2.5], to_m: [4, 2.5]}
    - {from_m: [4, 2.5], to_m: [-1.5, 2.5]}
    - {from_m: [-1.5, 2.5], to_m: [-1.5, -2.5]}
  tables:
    - {centre_m: [2.2, 1.6], size_m: [1.0, 0.6]}
objects:
  # textures: config/objects/<name>.png (sizes as config/objects/objects.yaml)
  - {name: cornflakes, shape: box, size_m: [0.07, 0.19, 0.28], colour_rgb: [220, 160, 30]}
  - {name: chips, shape: cylinder, size_m: [0.075, 0.075, 0.23], colour_rgb: [200, 40, 40], rest_m: [2.0, 1.6, 0.865]}
  - {name: muesli, shape: box, size_m: [0.07, 0.18, 0.26], colour_rgb: [30, 130, 60]}
robot:
  start_m: [0, 0]
people:
  - name: shower
    height_m: 1.62
    girth_scale: 0.9
    right_handed: false
    shirt_rgb: [200, 200, 60]
    hair_rgb: [120, 80, 40]
    start_m: [1.5, 0.0]
    start_yaw_rad: 3.14159265
    script:
      - stand: {duration_s: 1.0}
      - show: {object: cornflakes, duration_s: 5}
      - stand: {duration_s: 1.5}
      - show: {object: chips, duration_s: 5}
      - stand: {duration_s: 1.5}
      - show: {object: muesli, duration_s: 5}
      - stand: {duration_s: 5}
