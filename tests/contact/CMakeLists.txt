# tests/contact: the penetration and perforation check, part distances (core/contact)
mw_add_test(test_contact test_contact.cpp)
target_link_libraries(test_contact PRIVATE mw::contact)
