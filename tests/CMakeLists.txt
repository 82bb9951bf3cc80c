find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per tier; every test is registered with CTest by name.
function(orthopd_test_tier tier)
  file(GLOB tier_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*.cpp)
  add_executable(${tier}_tests ${tier_sources})
  target_link_libraries(${tier}_tests PRIVATE orthopd_core GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${tier}_tests PRIVATE
    ORTHOPD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ORTHOPD_CLI="$<TARGET_FILE:orthopd>")
  add_dependencies(${tier}_tests orthopd)
  gtest_discover_tests(${tier}_tests TEST_PREFIX "${tier}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${tier})
endfunction()

orthopd_test_tier(unit)
orthopd_test_tier(physics)
orthopd_test_tier(regression)

# A run that kills itself mid-way, for the physics tier's "what a dead run leaves" test.
add_executable(crash_run helpers/crash_run.cpp)
target_link_libraries(crash_run PRIVATE orthopd_core)
add_dependencies(physics_tests crash_run)
target_compile_definitions(physics_tests PRIVATE ORTHOPD_CRASH_RUN="$<TARGET_FILE:crash_run>")
