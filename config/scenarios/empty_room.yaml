# Idle benchmark: a furnished room, nobody in it, the robot standing still.
name: empty_room
seed: 1
duration_s: 60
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
    - {centre_m: [2.7, 2.0], yaw_rad: 0.0}
  shelves:
    - {centre_m: [5.0, -2.75], size_m: [1.0, 0.4, 1.8]}
robot:
  start_m: [0, 0]
