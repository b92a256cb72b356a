# The haptic bridge: leadtime_bridge (everything but main, also linked into
# the unit tests) and the leadtime-bridge program. Device backends whose
# library is missing are left out; the program then says they are not built in.

add_library(leadtime_bridge STATIC
  bridge_client.cpp
  bridge_core.cpp
  device_factory.cpp
  device_loop.cpp
  hand_script.cpp
  hello_message.cpp
  sim_device.cpp
)
target_include_directories(leadtime_bridge PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(leadtime_bridge PUBLIC
  leadtime_shared Boost::boost Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)

find_package(SDL2 CONFIG QUIET)
if(TARGET SDL2::SDL2)
  target_sources(leadtime_bridge PRIVATE joystick_device.cpp)
  target_compile_definitions(leadtime_bridge PUBLIC LEADTIME_BRIDGE_HAVE_SDL2=1)
  target_link_libraries(leadtime_bridge PUBLIC SDL2::SDL2)
else()
  message(STATUS "leadtime-bridge: SDL2 not found (apt-get install libsdl2-dev); no joystick backend")
endif()

find_path(SPNAV_INCLUDE_DIR spnav.h)
find_library(SPNAV_LIBRARY spnav)
if(SPNAV_INCLUDE_DIR AND SPNAV_LIBRARY)
  target_sources(leadtime_bridge PRIVATE spacenav_device.cpp)
  target_compile_definitions(leadtime_bridge PUBLIC LEADTIME_BRIDGE_HAVE_SPNAV=1)
  target_include_directories(leadtime_bridge PRIVATE ${SPNAV_INCLUDE_DIR})
  target_link_libraries(leadtime_bridge PRIVATE ${SPNAV_LIBRARY})
else()
  message(STATUS "leadtime-bridge: libspnav not found (apt-get install libspnav-dev); no spacenav backend")
endif()

add_executable(leadtime-bridge main.cpp)
target_link_libraries(leadtime-bridge PRIVATE leadtime_bridge CLI11::CLI11)
