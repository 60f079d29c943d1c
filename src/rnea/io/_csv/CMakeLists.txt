# The CSV codec without its Python binding (module.cpp, in the top-level CMakeLists.txt),
# over the vendored fast_float and Dragonbox: see src/rnea/kernel/_core/CMakeLists.txt.
add_library(rnea_csv STATIC csv.cpp)
set_target_properties(rnea_csv PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rnea_csv SYSTEM PUBLIC third_party)
target_link_libraries(rnea_csv PUBLIC Threads::Threads)
rnea_compile_options(rnea_csv)
