# `cmake --install build --prefix P` puts the layers' static libraries in P/lib, their public
# headers in P/include/stoft, `stoft` and `stoft-runtime` in P/bin, the run-time assets in
# P/share/stoft (laid out as in the source tree, stoft/model/assets.h) and the CMake package in
# P/lib/cmake/stoft: find_package(stoft) gives stoft::model, solvers, planners, control,
# runtime, perception, sim, schema, config and reports.

include(CMakePackageConfigHelpers)

set(STOFT_EXPORTED_LAYERS model solvers planners control runtime perception sim config reports)
set(STOFT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/stoft)

foreach(layer IN LISTS STOFT_EXPORTED_LAYERS)
  install(TARGETS stoft_${layer} EXPORT stoftTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
# stoft::schema (config/'s table machinery, below runtime/) shares config/'s headers, installed above.
install(TARGETS stoft_schema EXPORT stoftTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS stoft stoft-runtime RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# What the binaries read at run time (the test data stays in the source tree).
set(STOFT_ASSET_DESTINATION ${CMAKE_INSTALL_DATADIR}/stoft)
install(FILES ${PROJECT_SOURCE_DIR}/model/assets/pearl.urdf
  DESTINATION ${STOFT_ASSET_DESTINATION}/model/assets)
install(FILES ${PROJECT_SOURCE_DIR}/runtime/config/pearl.yaml
  ${PROJECT_SOURCE_DIR}/runtime/config/stand60-walk30.txt
  DESTINATION ${STOFT_ASSET_DESTINATION}/runtime/config)
install(FILES ${PROJECT_SOURCE_DIR}/datasets/kicks-200.json
  ${PROJECT_SOURCE_DIR}/datasets/kicks-200-reference.json
  ${PROJECT_SOURCE_DIR}/datasets/README.md
  DESTINATION ${STOFT_ASSET_DESTINATION}/datasets)

install(EXPORT stoftTargets NAMESPACE stoft:: DESTINATION ${STOFT_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/stoftConfig.cmake.in
  ${PROJECT_BINARY_DIR}/stoftConfig.cmake INSTALL_DESTINATION ${STOFT_CMAKE_DIR}
  PATH_VARS STOFT_ASSET_DESTINATION)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/stoftConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/stoftConfig.cmake ${PROJECT_BINARY_DIR}/stoftConfigVersion.cmake
  DESTINATION ${STOFT_CMAKE_DIR})

# The build tree's asset root: share/stoft beside bin/, linked to the sources, so that the
# binaries and tests in build/bin find the assets the way the installed ones do.
set(STOFT_BUILD_ASSETS ${PROJECT_BINARY_DIR}/share/stoft)
file(MAKE_DIRECTORY ${STOFT_BUILD_ASSETS}/model ${STOFT_BUILD_ASSETS}/runtime)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/model/assets ${STOFT_BUILD_ASSETS}/model/assets SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/runtime/config ${STOFT_BUILD_ASSETS}/runtime/config SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/datasets ${STOFT_BUILD_ASSETS}/datasets SYMBOLIC)
