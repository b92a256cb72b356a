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

# The lock-free queues' stress tests again, under ThreadSanitizer: a data race
# between their two threads fails the run.
file(GLOB concurrency_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/concurrency/*_test.cpp)
add_executable(leadtime_tsan_tests ${concurrency_test_sources})
target_compile_options(leadtime_tsan_tests PRIVATE -fsanitize=thread -O1 -g)
target_link_options(leadtime_tsan_tests PRIVATE -fsanitize=thread)
target_include_directories(leadtime_tsan_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(leadtime_tsan_tests PRIVATE GTest::gtest_main Threads::Threads)
add_test(NAME concurrency_under_thread_sanitizer COMMAND leadtime_tsan_tests)
set_tests_properties(concurrency_under_thread_sanitizer PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
