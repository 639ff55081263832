# cpatch::robot: the URDF loader (urdfdom, private). The kinematics headers
# under include/cpatch/robot/ are header-only on Eigen and need only
# cpatch::core; this target adds load_urdf_chain_file/_string.
if(NOT CPATCH_BUILD_ROBOT)
  return()
endif()
find_package(urdfdom REQUIRED)

add_library(cpatch_robot STATIC urdf_loader.cpp)
add_library(cpatch::robot ALIAS cpatch_robot)
set_target_properties(cpatch_robot PROPERTIES EXPORT_NAME robot POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cpatch_robot PUBLIC cpatch::core PRIVATE urdfdom::urdfdom_model)
cpatch_configure_target(cpatch_robot)

# The shipped models, next to the headers' C++ factories of the same chains.
set(CPATCH_ROBOT_MODEL_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/models/coman_like_upper_body.urdf
  ${CMAKE_CURRENT_SOURCE_DIR}/models/franka_panda.urdf
  ${CMAKE_CURRENT_SOURCE_DIR}/models/kuka_iiwa14.urdf)
install(FILES ${CPATCH_ROBOT_MODEL_FILES} DESTINATION "${CMAKE_INSTALL_DATADIR}/cpatch/robots")

list(APPEND CPATCH_EXPORTED_COMPONENTS robot)
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
