# The bounded fault campaign (tools/faults, docs/faults.md): 7 faults against the whole
# daemon, about 2 minutes. Fails if the daemon dies or does not recover from one of them;
# the target misses (detection, recovery time) are in its CSV and docs/faults.md.
if(TARGET attention-faults)
  add_test(NAME fault_campaign_quick COMMAND attention-faults --quick)
  set_tests_properties(fault_campaign_quick PROPERTIES LABELS "daemon;heavy;faults" TIMEOUT 420)
endif()
