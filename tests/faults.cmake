# The bounded fault campaign (tools/faults, docs/faults.md): 7 faults against the whole
# daemon, about 2 minutes. Fails if the daemon dies or does not recover from one of them;
# the target misses (detection, recovery time) are in its CSV and docs/faults.md.
if(TARGET attention-faults)
  add_test(NAME fault_campaign_quick COMMAND attention-faults --quick)
  # RUN_SERIAL: the campaign measures detection and recovery in real time. Beside soak_short
  # on 2 cores, one case (scip_babble, on a fresh clone) ended with a device not ok 6 s after
  # its fault; alone, every run passed.
  set_tests_properties(fault_campaign_quick PROPERTIES LABELS "daemon;heavy;faults" TIMEOUT 420 RUN_SERIAL ON)
endif()
