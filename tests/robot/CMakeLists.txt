# Header-only kinematics: chain, FK, Jacobian, IK, manipulability, models.
cpatch_add_gtest(robot_test SOURCES
  chain_test.cpp forward_kinematics_test.cpp jacobian_test.cpp inverse_kinematics_test.cpp
  manipulability_test.cpp LABELS robot)

# Replaces the global operator new to count allocations: its own executable.
cpatch_add_gtest(robot_allocation_test SOURCES allocation_test.cpp LABELS robot)

# The urdfdom loader and the URDF twins of the built-in models.
# The test also talks to console_bridge (urdfdom's logger) directly.
if(TARGET cpatch_robot)
  find_package(console_bridge REQUIRED)
  cpatch_add_gtest(robot_urdf_test SOURCES urdf_loader_test.cpp
                   LIBS cpatch::robot console_bridge::console_bridge LABELS robot)
endif()
