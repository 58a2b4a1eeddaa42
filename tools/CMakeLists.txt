# tools: host commands and benchmarks (everything but firmware).
add_subdirectory(pos)
add_subdirectory(eval)
add_subdirectory(convert)
add_subdirectory(ssr)
add_subdirectory(sim)
if(GICI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
