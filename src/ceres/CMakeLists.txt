if(NOT CPATCH_BUILD_CERES)
  return()
endif()
find_package(Ceres 2.1 REQUIRED)

# cpatch::ceres: the weighted algebraic residual and a patch-fit backend on
# Ceres (cross-checks of the fast solver, robust or offline fits). Header-only:
# everything is a template over the points' scalar or a small inline class,
# so there is nothing to compile here; consumers link Ceres themselves.
add_library(cpatch_ceres INTERFACE)
add_library(cpatch::ceres ALIAS cpatch_ceres)
set_target_properties(cpatch_ceres PROPERTIES EXPORT_NAME ceres)
target_link_libraries(cpatch_ceres INTERFACE cpatch::core Ceres::ceres)

list(APPEND CPATCH_EXPORTED_COMPONENTS ceres)
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
