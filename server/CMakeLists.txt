add_subdirectory(intent)

add_library(leadtime_server STATIC
  config/json_fields.cpp
  config/server_config.cpp
  config/config_digest.cpp
  experiments/latin_square.cpp
  experiments/protocol.cpp
  experiments/protocol_display.cpp
  experiments/schedule.cpp
  experiments/trial_runner.cpp
  experiments/course_monitor.cpp
  experiments/study_states.cpp
  experiments/study_repository.cpp
  experiments/consent.cpp
  experiments/schedule_repository.cpp
  experiments/study_runs.cpp
  experiments/intent_analysis.cpp
  experiments/study_analysis.cpp
  experiments/analysis_report.cpp
  experiments/analysis_worker.cpp
  http/analysis_routes.cpp
  export/data_dictionary.cpp
  export/exporter.cpp
  export/export_jobs.cpp
  export/row_format.cpp
  export/zip_writer.cpp
  http/export_routes.cpp
  http/study_routes.cpp
  http/study_json.cpp
  http/sample_routes.cpp
  http/replay_socket.cpp
  experiments/replay.cpp
  storage/database.cpp
  storage/named_row.cpp
  storage/migrations.cpp
  storage/recorder.cpp
  storage/streams.cpp
  storage/stream_catalog.cpp
  storage/record_writer.cpp
  predict/correction_channel.cpp
  predict/smith_predictor.cpp
  predict/arm_predictor.cpp
  session/agent_link.cpp
  session/assistance.cpp
  session/console_slots.cpp
  session/catching_room.cpp
  session/driving_room.cpp
  session/input_arbiter.cpp
  session/prediction_monitor.cpp
  session/session.cpp
  session/session_core.cpp
  session/virtual_delay.cpp
  session/snapshot_json.cpp
  session/session_registry.cpp
  session/haptic_params.cpp
  session/session_provenance.cpp
  haptics/force_laws.cpp
  haptics/virtual_walls.cpp
  haptics/haptic_loop.cpp
  haptics/haptic_thread.cpp
  haptics/obstacle_field.cpp
  http/haptics_socket.cpp
  world/scene_json.cpp
  world/site_world.cpp
  http/access.cpp
  http/access_routes.cpp
  http/access_tokens.cpp
  http/api_router.cpp
  http/app_parts.cpp
  http/frame_socket.cpp
  http/http_session.cpp
  http/query.cpp
  http/route_replies.cpp
  http/route_table.cpp
  http/routes.cpp
  http/session_routes.cpp
  http/socket_routes.cpp
  http/input_message.cpp
  http/listener.cpp
  http/static_files.cpp
  http/websocket_session.cpp
  http/websocket_io.cpp
)
# The data dictionary is docs/data_dictionary.csv, built in (one copy of it).
file(READ ${CMAKE_SOURCE_DIR}/docs/data_dictionary.csv LEADTIME_DATA_DICTIONARY_CSV)
configure_file(export/data_dictionary_csv.hpp.in ${CMAKE_BINARY_DIR}/generated/server/export/data_dictionary_csv.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/data_dictionary.csv)

target_include_directories(leadtime_server PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(leadtime_server PRIVATE
  LEADTIME_MIGRATIONS_DIR="${LEADTIME_MIGRATIONS_DIR}"
  LEADTIME_PROTOCOLS_DIR="${LEADTIME_DATA_DIR}/protocols"
  LEADTIME_WEB_ROOT="${LEADTIME_WEB_ROOT}")
target_link_libraries(leadtime_server PUBLIC
  leadtime_shared leadtime_intent Boost::boost nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads
  PkgConfig::MINIZIP ZLIB::ZLIB)

add_executable(leadtime-server main.cpp)
target_link_libraries(leadtime-server PRIVATE leadtime_server CLI11::CLI11)
