# tests/contact: the penetration and perforation check, part distances (core/contact)
mw_add_test(test_contact test_contact.cpp)
target_link_libraries(test_contact PRIVATE mw::core)
# The automatic fix (core/contact/penetration_fix.h): plates, perforation, locks, undo, the sample.
mw_add_test(test_penetration_fix test_penetration_fix.cpp)
target_link_libraries(test_penetration_fix PRIVATE mw::core)
