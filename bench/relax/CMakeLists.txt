# Relaxation benchmark and peer smoothers (bench/relax).
add_executable(bench_relax bench_relax.cpp)
target_link_libraries(bench_relax PRIVATE mw::core mw::warnings)
target_include_directories(bench_relax PRIVATE ${PROJECT_SOURCE_DIR})

# The peers are benchmark-only programs, outside the product build unless asked for.
if(MW_BUILD_PEERS)
  find_package(OpenMesh QUIET)
  find_path(OPENMESH_INCLUDE_DIR OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh)
  find_library(OPENMESH_CORE_LIB OpenMeshCore)
  if(OPENMESH_INCLUDE_DIR AND OPENMESH_CORE_LIB)
    add_executable(peer_openmesh peer_openmesh.cpp)
    target_include_directories(peer_openmesh PRIVATE ${PROJECT_SOURCE_DIR} ${OPENMESH_INCLUDE_DIR})
    target_link_libraries(peer_openmesh PRIVATE ${OPENMESH_CORE_LIB})
    target_compile_definitions(peer_openmesh PRIVATE _USE_MATH_DEFINES)
  else()
    message(WARNING "MW_BUILD_PEERS: OpenMesh not found (apt install libopenmesh-dev)")
  endif()
  find_package(CGAL QUIET)
  if(CGAL_FOUND)
    add_executable(peer_cgal peer_cgal.cpp)
    target_include_directories(peer_cgal PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(peer_cgal PRIVATE CGAL::CGAL TBB::tbb)
  else()
    message(WARNING "MW_BUILD_PEERS: CGAL not found (apt install libcgal-dev)")
  endif()
endif()

# The floor of one relaxation iteration on this machine: bare sweeps on an ideal grid.
add_executable(bench_relax_floor bench_relax_floor.cpp)
target_link_libraries(bench_relax_floor PRIVATE mw::core mw::warnings)
target_include_directories(bench_relax_floor PRIVATE ${PROJECT_SOURCE_DIR})

# Relaxation after release (issue #15): a region of a large model relaxed locally.
add_executable(bench_relax_local bench_relax_local.cpp)
target_link_libraries(bench_relax_local PRIVATE mw::core mw::warnings)
target_include_directories(bench_relax_local PRIVATE ${PROJECT_SOURCE_DIR})
