# cpatch::task: the valve and object-grasp tasks compiled once (their run()
# instantiates the whole detect-fit-refine chain; consumers include only
# the declarations). Header-only dependencies only: cpatch::core.
add_library(cpatch_task STATIC valve_task.cpp object_grasp_task.cpp)
add_library(cpatch::task ALIAS cpatch_task)
set_target_properties(cpatch_task PROPERTIES EXPORT_NAME task POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cpatch_task PUBLIC cpatch::core)
cpatch_configure_target(cpatch_task)

list(APPEND CPATCH_EXPORTED_COMPONENTS task)
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
