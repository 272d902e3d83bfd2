# The short soak (tools/soak, docs/soak.md): 4 minutes of the whole daemon with visitors,
# gestures, live parameter changes and clients coming and going; fails on descriptor or
# thread growth after the 90 s warm-up, a resident-memory slope over 100 MB/h, or events
# lost by a subscriber. The long run's limit is 1 MB/h; a 2.5-minute window cannot resolve
# that (one run measured 43 MB/h of allocator warm-up), but a leak of 1 kB per camera
# frame (216 MB/h) or 350 B per laser scan (100 MB/h) fails it.
if(TARGET attention-soak)
  add_test(NAME soak_short COMMAND attention-soak --minutes 4 --warmup 90 --sample 5 --cycle 45 --max-rss-slope 100)
  set_tests_properties(soak_short PROPERTIES LABELS "daemon;heavy;soak" TIMEOUT 420)
endif()
