catra_library(catra_engine_session engine/session
  SOURCES session_log.cpp session_runner.cpp trial_json.cpp options_json.cpp folder_lock.cpp
  DEPS catra_engine_core catra_engine_procedures nlohmann_json::nlohmann_json
  PRIVATE_DEPS SQLite::SQLite3)
