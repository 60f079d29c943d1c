# The compiled kernel without its Python binding (module.cpp, in the top-level
# CMakeLists.txt): no Python or nanobind headers, so its compile lines do not change from
# one isolated build environment to the next and a reinstall reuses its objects.
#
# The sources compiled once per instruction set (RNEA_ISA = 0, 1, 2: RNEA_FOR_THIS_ISA in
# parallel.hpp), each set's copy an object library of its own, so that the copies of the
# heaviest code compile side by side.
set(rnea_isa_sources driver_sets.cpp lanes.cpp)
set(rnea_isa_objects)
foreach(isa 0 1 2)
  add_library(rnea_isa${isa} OBJECT ${rnea_isa_sources})
  target_compile_definitions(rnea_isa${isa} PRIVATE RNEA_ISA=${isa})
  set_target_properties(rnea_isa${isa} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  rnea_compile_options(rnea_isa${isa})
  list(APPEND rnea_isa_objects $<TARGET_OBJECTS:rnea_isa${isa}>)
endforeach()
# The recursion's fused multiply-add builds (RNEA_ISA_3, RNEA_ISA_4 of parallel.hpp; empty
# where the build has no instruction sets), with contractions on for lanes.cpp alone.
foreach(isa 3 4)
  add_library(rnea_isa${isa} OBJECT lanes.cpp)
  target_compile_definitions(rnea_isa${isa} PRIVATE RNEA_ISA=${isa})
  set_target_properties(rnea_isa${isa} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  rnea_compile_options(rnea_isa${isa})
  if(NOT MSVC)
    target_compile_options(rnea_isa${isa} PRIVATE -ffp-contract=fast)
  endif()
  list(APPEND rnea_isa_objects $<TARGET_OBJECTS:rnea_isa${isa}>)
endforeach()
add_library(rnea_kernel STATIC drivers.cpp derivatives.cpp regressor.cpp kinematics.cpp
            contacts.cpp contact_qp.cpp ${rnea_isa_objects})
set_target_properties(rnea_kernel PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(rnea_kernel PUBLIC Threads::Threads)
rnea_compile_options(rnea_kernel)
