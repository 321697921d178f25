# The session report (`catra report`, issue 15): an output of the apps layer,
# beside render/. It reads a finished session (engine/session's log,
# engine/maps' maps.json and pictures), renders the person's view (render/)
# and prints the page through headless Chromium (a subprocess).
catra_library(catra_report report
  SOURCES html.cpp timeline.cpp session_report.cpp chromium.cpp
  DEPS catra_engine_session catra_engine_maps catra_render
  PRIVATE_DEPS OpenSSL::Crypto nlohmann_json::nlohmann_json)
