# Operator intent (thesis §4.1.1, §4.4–4.5): the minimum-jerk model, the
# on-line endpoint predictor, catch-intent detection, and the off-line
# multi-MJ fit. Pure computation: no threads, no I/O.
add_library(leadtime_intent STATIC
  endpoint_predictor.cpp
  hand_filter.cpp
  intent_detector.cpp
  minimum_jerk.cpp
  mj_fit.cpp
)
target_include_directories(leadtime_intent PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(leadtime_intent PUBLIC leadtime_shared Eigen3::Eigen)
