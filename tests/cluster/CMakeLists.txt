# Scale-out recipes (scripts/cluster/): a grid sweep split into 3 shards by GNU parallel merges
# into the unsharded run's files byte for byte. Needs `parallel` (the Makefile's APT_PACKAGES).
add_test(NAME cluster.parallel_shards_merge_exactly
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/parallel_shards_test.sh $<TARGET_FILE:stoft>
    ${PROJECT_SOURCE_DIR}/scripts/cluster/sweep-parallel.sh ${CMAKE_CURRENT_BINARY_DIR}/parallel)
stoft_test_timeout(timeout 120)
set_tests_properties(cluster.parallel_shards_merge_exactly PROPERTIES TIMEOUT ${timeout})
