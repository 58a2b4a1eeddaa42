# Helpers that give every gici-fw target the same warnings and sanitizer flags.
# Third-party code (Debian packages) is consumed through imported targets and is
# never compiled with these flags.

set(GICI_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)
if(GICI_WERROR)
  list(APPEND GICI_WARNING_FLAGS -Werror)
endif()

if(GICI_SANITIZE STREQUAL "address")
  set(GICI_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                           -fno-omit-frame-pointer)
elseif(GICI_SANITIZE STREQUAL "thread")
  set(GICI_SANITIZER_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
elseif(NOT GICI_SANITIZE STREQUAL "")
  message(FATAL_ERROR "GICI_SANITIZE must be '', 'address' or 'thread', not '${GICI_SANITIZE}'")
else()
  set(GICI_SANITIZER_FLAGS "")
endif()
if(GICI_SANITIZER_FLAGS)
  add_compile_options(${GICI_SANITIZER_FLAGS})
  add_link_options(${GICI_SANITIZER_FLAGS})
endif()

# gici_target_flags(<target>): warnings for one of our own targets.
function(gici_target_flags target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE ${GICI_WARNING_FLAGS})
endfunction()

# gici_library(<name> SOURCES ... DEPS ...): a room's library target.
function(gici_library name)
  cmake_parse_arguments(ARG "" "INCLUDE_DIR" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_INCLUDE_DIR)
    set(ARG_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${ARG_INCLUDE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  gici_target_flags(${name})
endfunction()

# gici_test(<name> SOURCES ... DEPS ... [LABELS ...]): a GoogleTest executable, registered with CTest.
function(gici_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} gici_test_paths GTest::gtest GTest::gmock
                                        GTest::gtest_main)
  # GICI_SHARED_DATA_DIR, GICI_SOURCE_DIR and GICI_BINARY_DIR come from the
  # force-included header; only gici_test_paths is compiled with the folders.
  target_compile_options(${name} PRIVATE
    -include ${PROJECT_SOURCE_DIR}/test/support/gici_test_paths.hpp)
  gici_target_flags(${name})
  # TIMEOUT: the slowest test takes about 130 s (a whole replay under TSan or
  # qemu-user); a test that hangs fails after 10 minutes instead of CTest's 25.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 600)
endfunction()

# gici_globbed_library(<name> <dir> PUBLIC_DEPS ... PRIVATE_DEPS ...): a library made of
# <dir>/src/*.cpp with public headers in <dir>/include. A room with headers only yet
# becomes an INTERFACE library.
function(gici_globbed_library name dir)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/src/*.cpp)
  if(sources)
    gici_library(${name} SOURCES ${sources} INCLUDE_DIR ${dir}/include
                 PUBLIC_DEPS ${ARG_PUBLIC_DEPS} PRIVATE_DEPS ${ARG_PRIVATE_DEPS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${dir}/include)
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
endfunction()
