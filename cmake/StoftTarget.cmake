# Warnings and language level for the project's own targets only (no global flags).
function(stoft_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  if(STOFT_SANITIZE)
    # AddressSanitizer + UndefinedBehaviorSanitizer (`make sanitize`): every report is fatal.
    set(flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_compile_options(${target} PRIVATE ${flags})
    target_link_options(${target} PUBLIC ${flags})
  endif()
endfunction()

# stoft_layer(<name> SOURCES ... DEPS ...): library stoft_<name>, alias stoft::<name>,
# public headers under <name>/include.
function(stoft_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(stoft_${name} STATIC ${L_SOURCES})
  add_library(stoft::${name} ALIAS stoft_${name})
  target_include_directories(stoft_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # Installed and exported as stoft::<name> (cmake/StoftInstall.cmake).
  set_target_properties(stoft_${name} PROPERTIES EXPORT_NAME ${name})
  target_link_libraries(stoft_${name} PUBLIC ${L_DEPS} PRIVATE ${L_PRIVATE_DEPS})
  stoft_target_defaults(stoft_${name})
endfunction()
