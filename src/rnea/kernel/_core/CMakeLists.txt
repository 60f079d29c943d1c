# The compiled kernel without its Python binding (module.cpp, in the top-level
# CMakeLists.txt): no Python or nanobind headers, so its compile lines do not change from
# one isolated build environment to the next and a reinstall reuses its objects.
add_library(rnea_kernel STATIC drivers.cpp derivatives.cpp regressor.cpp kinematics.cpp
            contacts.cpp contact_qp.cpp)
set_target_properties(rnea_kernel PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(rnea_kernel PUBLIC Threads::Threads)
rnea_compile_options(rnea_kernel)
