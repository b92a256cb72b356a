include(GoogleTest)

add_executable(leadtime_unit_tests
  unit/protocol/wire_test.cpp
  unit/models/diff_drive_test.cpp
  unit/core/endpoint_test.cpp
  unit/agent/command_schedule_test.cpp
  unit/storage/migrations_test.cpp
  unit/storage/recorder_test.cpp
  unit/config/server_config_test.cpp
  unit/http/input_message_test.cpp
  unit/http/static_files_test.cpp
)
target_link_libraries(leadtime_unit_tests PRIVATE leadtime_server leadtime_agent GTest::gtest_main)
target_compile_definitions(leadtime_unit_tests PRIVATE
  LEADTIME_MIGRATIONS_DIR="${LEADTIME_MIGRATIONS_DIR}")
gtest_discover_tests(leadtime_unit_tests DISCOVERY_TIMEOUT 60)

add_executable(leadtime_bench bench/protocol_bench.cpp)
target_link_libraries(leadtime_bench PRIVATE leadtime_shared benchmark::benchmark)
