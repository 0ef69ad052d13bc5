# mw::core: the model, topology, deck I/O, generator, quality metrics, relaxation, selection,
# the camera model. No Vulkan, GLFW or
# ImGui: the include path below is all it sees. Embree serves closest-point and ray queries.
add_library(mw_core STATIC
  base/result.cpp
  base/diagnostics.cpp
  base/fresh_storage.cpp
  base/json_locator.cpp
  model/model.cpp
  model/labels.cpp
  model/compare.cpp
  model/rigid.cpp
  model/units.cpp
  topology/topology.cpp
  topology/topology_reference.cpp
  topology/solid_faces.cpp
  io/deck.cpp
  io/deck_io.cpp
  io/export_materials.cpp
  io/file_io.cpp
  io/input_files.cpp
  io/output_files.cpp
  io/mapped_text.cpp
  io/text_fields.cpp
)
add_library(mw::core ALIAS mw_core)
target_include_directories(mw_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(glm REQUIRED)  # camera/camera.h (header-only maths)
target_link_libraries(mw_core PUBLIC TBB::tbb Threads::Threads nlohmann_json::nlohmann_json embree glm::glm PRIVATE mw::warnings)
target_compile_features(mw_core PUBLIC cxx_std_20)

# Each deck format keeps its own source list.
add_subdirectory(io/lsdyna)
add_subdirectory(io/radioss)
add_subdirectory(io/nastran)
add_subdirectory(io/abaqus)
add_subdirectory(generate)
add_subdirectory(quality)
add_subdirectory(features)
add_subdirectory(relax)
add_subdirectory(deform)
add_subdirectory(select)
add_subdirectory(edit)
add_subdirectory(geodesic)
target_link_libraries(mw_core PUBLIC mw::geodesic)
add_subdirectory(contact)
