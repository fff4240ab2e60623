# ldv_ui: Dear ImGui panels (one per file in src/panels) that draw only from engine snapshots and push
# only typed commands (ldv/control/commands.h, snapshot.h). Also the GL texture helpers, the scripted
# operator input used by the GUI test, screenshots, and a demo link (src/dev) that fabricates
# snapshots for UI development without an engine.
# The UI needs only ldv_control's contract (commands.h, snapshot.h), never the engine's code: link
# the contract headers alone so that ldv_ui neither pulls in nor waits for the whole engine.
add_library(ldv_control_contract INTERFACE)
target_include_directories(ldv_control_contract INTERFACE ${PROJECT_SOURCE_DIR}/engine/control/include)
target_link_libraries(ldv_control_contract INTERFACE opencv_core)
ldv_add_library(ldv_ui PUBLIC ldv_control_contract PkgConfig::IMGUI glfw OpenGL::GL Threads::Threads
                PRIVATE opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
