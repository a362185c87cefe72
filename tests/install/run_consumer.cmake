# Installs the build tree into WORK/prefix, configures and builds tests/install/consumer against
# it, and runs what it built and the installed binaries: the package, headers, libraries and
# assets are complete, and the binaries find their assets relative to themselves.
# cmake -DBUILD=<build tree> -DCONSUMER=<consumer source> -DWORK=<scratch> -DCXX=<compiler> -P
foreach(var BUILD CONSUMER WORK CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake: -D${var}= is required")
  endif()
endforeach()

function(run)
  cmake_parse_arguments(R "" "EXPECT" "COMMAND" ${ARGN})
  execute_process(COMMAND ${R_COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  TIMEOUT 300)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${R_COMMAND}\n${out}\n${err}")
  endif()
  if(DEFINED R_EXPECT AND NOT out MATCHES "${R_EXPECT}")
    message(FATAL_ERROR "${R_COMMAND}: output does not match '${R_EXPECT}':\n${out}")
  endif()
  message(STATUS "ok: ${R_COMMAND}")
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
run(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})

set(launcher)
if(DEFINED ENV{CMAKE_CXX_COMPILER_LAUNCHER})
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=$ENV{CMAKE_CXX_COMPILER_LAUNCHER})
endif()
run(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER} -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
            -DCMAKE_CXX_COMPILER=${CXX} ${launcher} -DCMAKE_PREFIX_PATH=${prefix})
run(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build)
file(READ ${WORK}/build/asset_dir.txt asset_dir)
if(NOT asset_dir STREQUAL "${prefix}/share/stoft")
  message(FATAL_ERROR "stoft_ASSET_DIR is '${asset_dir}', expected '${prefix}/share/stoft'")
endif()
run(COMMAND ${WORK}/build/plan_a_kick ${asset_dir} EXPECT "status (converged|feasible).*robot ")

# The installed binaries, run from elsewhere: the robot model and the default problem set come
# from prefix/share/stoft.
run(COMMAND ${prefix}/bin/stoft plan EXPECT "\"status\": \"(converged|feasible)\"")
run(COMMAND ${prefix}/bin/stoft sim --scenario stand --duration 0.05 EXPECT "\"scenario\"")
run(COMMAND ${prefix}/bin/stoft bench plan --repeats 1 EXPECT "\"problems\": 200")
run(COMMAND ${prefix}/bin/stoft-runtime --help EXPECT "--config")
