# leadtime-subject: a simulated operator for catching sessions (the
# synthetic subject of server/intent/ on a console's WebSocket).
# leadtime_subject (everything but main) is linked into the unit tests too.
add_library(leadtime_subject STATIC
  console_frames.cpp
  subject_client.cpp
)
target_include_directories(leadtime_subject PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(leadtime_subject PUBLIC
  leadtime_intent leadtime_shared Boost::boost Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)

add_executable(leadtime-subject main.cpp)
target_link_libraries(leadtime-subject PRIVATE leadtime_subject CLI11::CLI11)
