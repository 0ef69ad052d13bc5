# tests/io/lsdyna: mw_add_test() lines of the lsdyna reader/writer tests.
mw_add_test(test_lsdyna
  test_lsdyna_layouts.cpp
  test_lsdyna_errors.cpp
  test_lsdyna_writer.cpp
  test_lsdyna_models.cpp
  test_lsdyna_mapped.cpp
  test_lsdyna_fast_fields.cpp
  test_lsdyna_materials.cpp
  test_lsdyna_hostile.cpp
)
