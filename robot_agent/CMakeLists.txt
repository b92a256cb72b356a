add_library(leadtime_agent STATIC
  agent.cpp
  agent_core.cpp
  command_schedule.cpp
  sim_robot.cpp
  catching/catch_judge.cpp
  catching/launcher.cpp
  catching/recorded_balls.cpp
)
target_include_directories(leadtime_agent PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(leadtime_agent PUBLIC leadtime_shared Boost::boost Threads::Threads)

add_executable(leadtime-agent main.cpp)
target_link_libraries(leadtime-agent PRIVATE leadtime_agent CLI11::CLI11)
