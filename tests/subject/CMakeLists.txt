# leadtime-subject, a test client: a SIMULATED operator for catching sessions
# (the synthetic subject, subject_model.hpp, on a console's WebSocket), and
# the synthetic operator of the intent benchmarks (synthetic_operator.hpp).
# leadtime_subject (everything but main) is linked into the unit tests and
# the benchmarks too.
add_library(leadtime_subject STATIC
  console_frames.cpp
  join_url.cpp
  subject_client.cpp
  subject_model.cpp
  synthetic_operator.cpp
)
target_include_directories(leadtime_subject PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(leadtime_subject PUBLIC
  leadtime_intent leadtime_shared Boost::boost Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)

add_executable(leadtime-subject main.cpp)
target_link_libraries(leadtime-subject PRIVATE leadtime_subject CLI11::CLI11)
