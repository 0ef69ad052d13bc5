# Penetration and perforation check between shell parts, part-to-part distances (core/contact,
# issue 17). Its own library on top of mw_core (it uses relax/distance's closest-point code and
# the model): the CLI, the fix and the fields link mw::contact.
add_library(mw_contact STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/penetration.cpp
)
add_library(mw::contact ALIAS mw_contact)
target_include_directories(mw_contact PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mw_contact PUBLIC mw::core TBB::tbb embree PRIVATE mw::warnings)
target_compile_features(mw_contact PUBLIC cxx_std_20)
