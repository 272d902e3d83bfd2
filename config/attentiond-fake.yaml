# attentiond on simulated hardware (attentiond --fake). Every device is driven by the
# simulated world of the scenario below; everything else as in attentiond.yaml.
# All keys: docs/config.md (attentiond --print-schema).
daemon:
  realtime: warn                 # dev machines and CI: SCHED_FIFO if permitted, no mlockall
  socket: /run/attentiond/attentiond.sock
  print_events: true

sim:
  scenario: config/scenarios/demo.yaml  # --scenario overrides
  targets_from_scenario: true

devices:
  laser_low:  {driver: sim}
  laser_high: {driver: sim}
  tof:        {driver: sim}
  colour:     {driver: sim}
  odometry:   {driver: sim}
  joints:     {driver: sim}
