# Benchmarks: plain executables that print throughput and medians (--json for machines).
add_subdirectory(io)
add_subdirectory(quality)
add_subdirectory(region)
add_subdirectory(relax)
add_subdirectory(topology)
if(MW_BUILD_ENGINE)
  add_subdirectory(render)
endif()
