# Installs the build tree into a staging prefix, then configures, builds and
# runs a consumer project that uses find_package(cpatch REQUIRED COMPONENTS pcl).
set(stage "${CMAKE_CURRENT_BINARY_DIR}/stage")
set(consumer_build "${CMAKE_CURRENT_BINARY_DIR}/consumer-build")
add_test(NAME package_install
         COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${stage}" --config $<CONFIG>)
add_test(NAME package_consumer_configure
         COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_SOURCE_DIR}/consumer" -B "${consumer_build}"
                 -DCMAKE_PREFIX_PATH=${stage} -DCMAKE_BUILD_TYPE=Release)
add_test(NAME package_consumer_build COMMAND "${CMAKE_COMMAND}" --build "${consumer_build}" -j2)
add_test(NAME package_consumer_run COMMAND "${consumer_build}/cpatch_consumer")
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP cpatch_stage LABELS "package")
set_tests_properties(package_consumer_configure PROPERTIES FIXTURES_REQUIRED cpatch_stage
                     FIXTURES_SETUP cpatch_consumer_configured LABELS "package")
set_tests_properties(package_consumer_build PROPERTIES FIXTURES_REQUIRED cpatch_consumer_configured
                     FIXTURES_SETUP cpatch_consumer_built LABELS "package" TIMEOUT 600)
set_tests_properties(package_consumer_run PROPERTIES FIXTURES_REQUIRED cpatch_consumer_built LABELS "package"
                     PASS_REGULAR_EXPRESSION "consumer ok")
