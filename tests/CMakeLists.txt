# doctest executables, one per area, each registered with CTest. Real decks are read from
# ../shared/models beside the checkout (MW_MODELS_DIR).
set(MW_MODELS_DIR "${PROJECT_SOURCE_DIR}/../shared/models" CACHE PATH "Folder of the shared real decks")

add_library(mw_test_main OBJECT support/test_main.cpp)
target_link_libraries(mw_test_main PUBLIC doctest::doctest)

# mw_add_test(NAME source...): one test executable linked with core and doctest.
function(mw_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mw_test_main mw::core doctest::doctest mw::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MW_MODELS_DIR="${MW_MODELS_DIR}"
    MW_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MW_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output"
    MW_CLI_PATH="$<TARGET_FILE:meshwright>")
  add_dependencies(${name} meshwright)
  add_test(NAME ${name} COMMAND ${name})
  # "core" tests also run under the sanitizers (tools/sanitize-and-fuzz.sh).
  set_tests_properties(${name} PROPERTIES LABELS core)
endfunction()

mw_add_test(test_base base/test_byte_scan.cpp base/test_json_locator.cpp base/test_text_fields.cpp base/test_labels.cpp base/test_compare.cpp)
# Deck length units and rigid parts/bodies of every format (issue 13, whole-model awareness).
mw_add_test(test_model model/test_units.cpp model/test_rigid_formats.cpp)
add_subdirectory(io)
add_subdirectory(topology)
add_subdirectory(generate)
add_subdirectory(quality)
add_subdirectory(features)
add_subdirectory(relax)
add_subdirectory(deform)
add_subdirectory(select)
add_subdirectory(camera)
add_subdirectory(visibility)
add_subdirectory(edit)
add_subdirectory(journal)
add_subdirectory(geodesic)
add_subdirectory(contact)
if(MW_BUILD_ENGINE)
  add_subdirectory(engine)
  add_subdirectory(editor)
endif()
add_subdirectory(edit_script)
add_subdirectory(cli)

# The #include lines against the layers (core never includes engine/ or editor/, engine never
# editor/, a module's detail/ headers stay inside it and its tests), and the checker's own test
# on temporary trees with bad includes, so that the first check is known to be able to fail.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME check_layers COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
  add_test(NAME check_layers_self_test COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_layers.py --self-test)
else()
  message(WARNING "python3 not found: the check_layers tests are not registered")
endif()
