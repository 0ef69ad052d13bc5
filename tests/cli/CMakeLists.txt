# tests/cli: mw_add_test() lines of this area.
mw_add_test(test_cli_info test_cli_info.cpp)
# Real decks: passes once the deck readers land (until then every case stops at exit 2).
mw_add_test(test_cli_info_decks test_cli_info_decks.cpp)
# `meshwright render` (needs the engine and lavapipe; labelled "engine" like the render tests).
if(MW_BUILD_ENGINE)
  mw_add_test(test_cli_render test_cli_render.cpp)
  set_tests_properties(test_cli_render PROPERTIES LABELS engine
                       ENVIRONMENT "VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
  # --field penetration and part-distance on the generated overlap sample (issue 17).
  mw_add_test(test_cli_render_contact test_cli_render_contact.cpp)
  set_tests_properties(test_cli_render_contact PROPERTIES LABELS engine
                       ENVIRONMENT "VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")
endif()
# Hostile values, Latin-1 titles in JSON, selection limits, allocation failures (issue 12).
mw_add_test(test_cli_hostile test_cli_hostile.cpp)
# Command-line conventions: error style, formats from extensions, --mkdir, outputs that collide (issue 13).
mw_add_test(test_cli_conventions test_cli_conventions.cpp)
# --json the same in every command (issue 13).
mw_add_test(test_cli_json test_cli_json.cpp)
# `meshwright edit`: script errors, end to end on real decks, the docs' examples (issue 14).
mw_add_test(test_cli_edit test_cli_edit.cpp)
target_compile_definitions(test_cli_edit PRIVATE MW_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
# `meshwright edit`'s relax-local operation (issue 15): parse, errors, end to end with merge.
mw_add_test(test_cli_relax_local test_cli_relax_local.cpp)
# `meshwright penetration` (issue 17): check exit codes, table, report, --fix -o, usage errors, real decks, the script op.
mw_add_test(test_cli_penetration test_cli_penetration.cpp)
