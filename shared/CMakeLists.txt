configure_file(core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/shared/core/version.hpp @ONLY)

add_library(leadtime_shared STATIC
  core/clock.cpp
  core/endpoint.cpp
  protocol/wire.cpp
  models/diff_drive.cpp
)
target_include_directories(leadtime_shared PUBLIC
  ${CMAKE_SOURCE_DIR}
  ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(leadtime_shared PUBLIC Eigen3::Eigen Boost::boost)
