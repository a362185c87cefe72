# The installed tree and its CMake package, used by a project outside the source tree
# (run_consumer.cmake). It installs the whole build, so it runs after everything is built.
add_test(NAME Install.AConsumerProjectPlansAKick
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
          -DCONSUMER=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-work -DCXX=${CMAKE_CXX_COMPILER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
stoft_test_timeout(timeout 600)
set_tests_properties(Install.AConsumerProjectPlansAKick PROPERTIES TIMEOUT ${timeout})
