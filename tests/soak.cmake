# The short soak (tools/soak, docs/soak.md): 4 minutes of the whole daemon with visitors,
# gestures, live parameter changes and clients coming and going; fails on descriptor or
# thread growth after the warm-up, a resident-memory slope over 60 MB/h (the long run's
# limit is 1 MB/h; a 3-minute window cannot resolve that, but a leak per scan or per
# frame shows as hundreds of MB/h), or events lost by a subscriber.
if(TARGET attention-soak)
  add_test(NAME soak_short COMMAND attention-soak --minutes 4 --warmup 90 --sample 5 --cycle 45 --max-rss-slope 60)
  set_tests_properties(soak_short PROPERTIES LABELS "daemon;heavy;soak" TIMEOUT 420)
endif()
