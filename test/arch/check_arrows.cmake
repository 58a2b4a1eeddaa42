# Fails when a room includes a header of a room it must not depend on.
#
# Driver headers live under drivers/<name>/include/gici/<prefix>/; every such
# prefix counts as a driver header. Rules are "room|prefix,prefix,...".
file(GLOB driver_prefix_dirs LIST_DIRECTORIES true ${SOURCE_DIR}/drivers/*/include/gici/*)
set(driver_prefixes "gici/drivers/")
foreach(dir ${driver_prefix_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(prefix ${dir} NAME)
    list(APPEND driver_prefixes "gici/${prefix}/")
  endif()
endforeach()
list(REMOVE_DUPLICATES driver_prefixes)
list(JOIN driver_prefixes "," drivers)

set(rules
  "core|gici/hal/,gici/sim/,${drivers},gici/estimator/,gici/replay/,gici/fw/"
  "hal|gici/sim/,${drivers},gici/estimator/,gici/replay/,gici/fw/"
  "drivers|gici/hal/linux/,gici/sim/,gici/estimator/,gici/replay/,gici/fw/"
  "estimator|gici/hal/,gici/sim/,${drivers},gici/replay/,gici/fw/"
  "host|gici/hal/linux/,gici/estimator/,gici/fw/"
  "host/sim/scenario|gici/hal/linux/,gici/hal/,gici/sim/,gici/replay/,gici/fw/"
  "tools|gici/fw/")

set(violations "")
set(checked 0)
foreach(rule IN LISTS rules)
  string(FIND "${rule}" "|" bar)
  string(SUBSTRING "${rule}" 0 ${bar} room)
  math(EXPR rest_at "${bar} + 1")
  string(SUBSTRING "${rule}" ${rest_at} -1 prefix_text)
  string(REPLACE "," ";" prefixes "${prefix_text}")
  file(GLOB_RECURSE files ${SOURCE_DIR}/${room}/*.hpp ${SOURCE_DIR}/${room}/*.cpp)
  if(room STREQUAL "hal")
    # hal/linux is the backend and may include the interfaces and its own headers.
    list(FILTER files EXCLUDE REGEX "/hal/linux/")
  endif()
  if(room STREQUAL "host")
    # The scenario simulator uses the estimator's models (its own rule in the list above).
    list(FILTER files EXCLUDE REGEX "/host/sim/scenario/")
  endif()
  if(room STREQUAL "tools")
    # The benchmarks measure the firmware's own stages (tools/bench/export_bench.cpp).
    list(FILTER files EXCLUDE REGEX "/tools/bench/")
  endif()
  foreach(file IN LISTS files)
    math(EXPR checked "${checked} + 1")
    file(STRINGS ${file} includes REGEX "^#include [<\"]gici/")
    foreach(line IN LISTS includes)
      foreach(prefix IN LISTS prefixes)
        string(FIND "${line}" "${prefix}" at)
        if(NOT at EQUAL -1)
          file(RELATIVE_PATH rel ${SOURCE_DIR} ${file})
          list(APPEND violations "${rel}: ${line} (room '${room}' must not include ${prefix})")
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
# hal interfaces must not include the Linux backend either.
file(GLOB_RECURSE hal_iface ${SOURCE_DIR}/hal/include/*.hpp ${SOURCE_DIR}/hal/src/*.cpp)
foreach(file IN LISTS hal_iface)
  file(STRINGS ${file} includes REGEX "^#include [<\"]gici/hal/linux/")
  if(includes)
    file(RELATIVE_PATH rel ${SOURCE_DIR} ${file})
    list(APPEND violations "${rel}: hal interfaces must not include hal/linux")
  endif()
endforeach()
if(violations)
  string(REPLACE ";" "\n  " text "${violations}")
  message(FATAL_ERROR "dependency arrows broken:\n  ${text}")
endif()
message(STATUS "dependency arrows hold (${checked} files checked)")
