# ldv_log: the session log, one JSON object per line, written so that a kill -9 at any moment leaves
# a parseable file (every line goes out in one write(2) on an O_APPEND descriptor).
ldv_add_library(ldv_log PUBLIC nlohmann_json::nlohmann_json)
