configure_file(core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/shared/core/version.hpp @ONLY)
# The console frames' schema is docs/console-frames.schema.json, built in (one copy of it).
file(READ ${CMAKE_SOURCE_DIR}/docs/console-frames.schema.json LEADTIME_CONSOLE_FRAMES_SCHEMA)
configure_file(protocol/console_frames_schema_json.hpp.in
  ${CMAKE_BINARY_DIR}/generated/shared/protocol/console_frames_schema_json.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/console-frames.schema.json)

# Every .cpp under shared/ belongs to the library both programs link.
file(GLOB_RECURSE shared_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(leadtime_shared STATIC ${shared_sources})
target_include_directories(leadtime_shared PUBLIC
  ${CMAKE_SOURCE_DIR}
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(leadtime_shared PUBLIC Eigen3::Eigen Boost::boost OpenSSL::Crypto nlohmann_json::nlohmann_json
  CLI11::CLI11 spdlog::spdlog)
# Asio and Beast compiled once, in core/boost_net.cpp, rather than in every
# file that uses them.
target_compile_definitions(leadtime_shared PUBLIC BOOST_ASIO_SEPARATE_COMPILATION BOOST_BEAST_SEPARATE_COMPILATION)
