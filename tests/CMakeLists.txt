include(GoogleTest)

# Every tests/unit/<area>/<name>_test.cpp is part of the suite.
file(GLOB_RECURSE unit_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(leadtime_unit_tests ${unit_test_sources})
target_link_libraries(leadtime_unit_tests PRIVATE leadtime_server leadtime_agent GTest::gtest_main)
target_compile_definitions(leadtime_unit_tests PRIVATE
  LEADTIME_MIGRATIONS_DIR="${LEADTIME_MIGRATIONS_DIR}")
gtest_discover_tests(leadtime_unit_tests DISCOVERY_TIMEOUT 60)

add_executable(leadtime_bench bench/protocol_bench.cpp)
target_link_libraries(leadtime_bench PRIVATE leadtime_shared benchmark::benchmark)

# The prediction benchmark: a program, built by default, printing JSON lines.
add_executable(bench_prediction bench/bench_prediction.cpp)
target_link_libraries(bench_prediction PRIVATE leadtime_server leadtime_agent ${OpenCV_LIBS})
