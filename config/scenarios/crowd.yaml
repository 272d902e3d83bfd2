# Several people walking through a large room at once, crossing in front of the robot:
# for tracking (occlusions, close passes, people entering and leaving). Format: docs/sim.md.
name: crowd
seed: 31
duration_s: 45
room:
  walls:
    - {from_m: [-3, -4], to_m: [8, -4]}
    - {from_m: [8, -4], to_m: [8, 4]}
    - {from_m: [8, 4], to_m: [-3, 4]}
    - {from_m: [-3, 4], to_m: [-3, -4]}
  tables:
    - {centre_m: [5.5, 2.5], size_m: [1.4, 0.8]}
  chairs:
    - {centre_m: [5.5, 1.7], yaw_rad: 1.5708}
    - {centre_m: [5.5, 3.3], yaw_rad: -1.5708}
robot:
  start_m: [0, 0]
  odometry_drift: 0.02
  motion:
    - {start_s: 20, duration_s: 4, wz_rad_s: 0.2}
people:
  - name: p1
    height_m: 1.55
    shirt_rgb: [200, 50, 50]
    start_m: [7.5, -3.5]
    script:
      - walk: {to_m: [[2.0, -1.0], [2.0, 2.5], [-2.5, 3.5]], speed_m_s: 1.0}
      - leave: {to_m: [[-2.8, 3.8]]}
  - name: p2
    height_m: 1.92
    girth_scale: 1.2
    shirt_rgb: [30, 30, 30]
    start_m: [-2.5, -3.5]
    enter_s: 2
    script:
      - walk: {to_m: [[3.0, 0.5], [7.0, 3.5]], speed_m_s: 1.3}
      - walk: {to_m: [[3.5, -3.0]], speed_m_s: 0.8}
      - stand: {duration_s: 3}
      - leave: {to_m: [[7.5, -3.8]], speed_m_s: 1.0}
  - name: p3
    height_m: 1.70
    shirt_rgb: [60, 160, 200]
    start_m: [4.0, 3.5]
    enter_s: 4
    script:
      - walk: {to_m: [[1.5, 0.3]], speed_m_s: 0.9}
      - turn_to_robot: {duration_s: 1}
      - stand: {duration_s: 6}
      - walk: {to_m: [[4.0, -3.5]], speed_m_s: 1.1}
      - leave: {to_m: [[7.8, -3.8]]}
  - name: p4
    height_m: 1.80
    shirt_rgb: [120, 200, 90]
    start_m: [7.5, 0.0]
    enter_s: 8
    script:
      - walk: {to_m: [[0.8, -2.5], [-2.0, -3.0], [-2.0, 2.0], [3.0, 2.0]], speed_m_s: 1.1}
      - leave: {to_m: [[7.8, 3.8]]}
  - name: p5
    height_m: 1.63
    girth_scale: 0.85
    shirt_rgb: [230, 140, 200]
    start_m: [-2.5, 0.5]
    enter_s: 12
    script:
      - walk: {to_m: [[6.5, 0.8], [6.5, -1.0], [1.2, -0.8]], speed_m_s: 1.4}
      - stand: {duration_s: 4}
      - leave: {to_m: [[-2.8, -3.8]], speed_m_s: 1.0}
