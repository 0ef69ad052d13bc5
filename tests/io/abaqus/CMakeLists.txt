# tests/io/abaqus: mw_add_test() lines of the abaqus reader/writer tests.
mw_add_test(test_abaqus
  test_abaqus_syntax.cpp
  test_abaqus_decks.cpp
  test_abaqus_writer.cpp
  test_abaqus_parallel.cpp
  test_abaqus_calculix.cpp
  test_abaqus_materials.cpp
  test_abaqus_hostile.cpp
  calculix_harness.cpp
)

