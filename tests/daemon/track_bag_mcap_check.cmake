# attention-eval track-bag reads MCAP (issue 19): the demo scenario recorded in lockstep by
# the daemon's own writer (daemon_lockstep_events --record, the same Recording as
# attentiond --record), then track-bag over the low laser and the odometry of that file.
# Checked: the file is read as MCAP with every low scan (40 Hz), and while Alice stands at
# (2.0, 0.3) m in the world (7.5-9.5 s into the demo; the robot at the origin, the low
# laser 0.20 m ahead of the base) a track is within 0.4 m of (1.8, 0.3) m in the scan's
# frame in at least 90 % of the scans; a topic that is not a LaserScan is a one-line
# error naming the file's LaserScan topics. Usage:
#   cmake -DREC=daemon_lockstep_events -DEVAL=attention-eval -DAWK=awk -DROOT=<source> -DWORK=<dir> -P track_bag_mcap_check.cmake
file(MAKE_DIRECTORY ${WORK})
set(rec ${WORK}/demo10.mcap)
execute_process(COMMAND ${REC} --scenario config/scenarios/demo.yaml --duration 10 --record ${rec}
                WORKING_DIRECTORY ${ROOT} OUTPUT_QUIET ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "recording run failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${EVAL} track-bag --bag ${rec} --scan-topic /scan_low --odom-topic /odom --out ${WORK}/tracks.csv
                WORKING_DIRECTORY ${ROOT} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(REMOVE ${rec})
  message(FATAL_ERROR "track-bag on the MCAP recording failed (${rc}): ${err}")
endif()
string(REGEX MATCH "\\(MCAP\\), ([0-9]+) scans on /scan_low" m "${err}")
if(NOT m OR CMAKE_MATCH_1 LESS 395 OR CMAKE_MATCH_1 GREATER 405)
  file(REMOVE ${rec})
  message(FATAL_ERROR "track-bag did not read ~400 low scans from the MCAP file: ${err}")
endif()
set(nscans ${CMAKE_MATCH_1})
string(REGEX MATCH "track-bag: ([0-9]+) scans," m "${err}")
if(NOT CMAKE_MATCH_1 EQUAL nscans)
  file(REMOVE ${rec})
  message(FATAL_ERROR "the summary says ${nscans} scans, track-bag tracked ${CMAKE_MATCH_1}: ${err}")
endif()
# per scan in the window: is a track within 0.4 m of (1.8, 0.3)?
execute_process(COMMAND ${AWK} -F, [=[
  NR > 1 && $1 >= 7.5 && $1 <= 9.5 { seen[$1] = 1; dx = $3 - 1.8; dy = $4 - 0.3; if (dx*dx + dy*dy < 0.16) hit[$1] = 1 }
  END { n = 0; h = 0; for (s in seen) n++; for (s in hit) h++; printf "%d %d", n, h }]=] ${WORK}/tracks.csv
  OUTPUT_VARIABLE counts RESULT_VARIABLE rc)
separate_arguments(counts)
list(GET counts 0 in_window)
list(GET counts 1 with_alice)
math(EXPR need "${in_window} * 9 / 10")
if(in_window LESS 60 OR with_alice LESS need)
  file(REMOVE ${rec})
  message(FATAL_ERROR "Alice is tracked in ${with_alice} of ${in_window} scans with tracks between 7.5 and 9.5 s (want >= 90 %)")
endif()
execute_process(COMMAND ${EVAL} track-bag --bag ${rec} --scan-topic /odom WORKING_DIRECTORY ${ROOT}
                OUTPUT_QUIET ERROR_VARIABLE err RESULT_VARIABLE rc)
file(REMOVE ${rec})
if(rc EQUAL 0 OR NOT err MATCHES "not a sensor_msgs/LaserScan topic in .*LaserScan topics: /scan_high, /scan_low|LaserScan topics: /scan_low, /scan_high")
  message(FATAL_ERROR "a non-LaserScan topic was not refused clearly (${rc}): ${err}")
endif()
message(STATUS "track-bag on MCAP: ${nscans} scans; Alice tracked in ${with_alice} of ${in_window} scans (7.5-9.5 s)")
