# Executables. Benchmarks and ldv-engine sub-commands register themselves (app/cli/registry.h), one
# file each, so adding one touches no shared list. Each executable links every layer library that
# exists in this build.
set(LDV_APP_LIBS)
foreach(lib ldv_geometry ldv_log ldv_devices ldv_sim ldv_drivers ldv_vision ldv_audio ldv_calib ldv_control)
  if(TARGET ${lib})
    list(APPEND LDV_APP_LIBS ${lib})
  endif()
endforeach()

add_library(ldv_cli STATIC cli/registry.cpp)
target_include_directories(ldv_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ldv_cli PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE ldv_options)

# The automatic mission on the simulator with truth beside it (ldv-engine mission, ldv-bench
# mission); app level because it reads the simulator's truth.
if(TARGET ldv_sim AND TARGET ldv_control)
  add_library(ldv_sim_mission STATIC sim_mission/sim_mission.cpp)
  target_include_directories(ldv_sim_mission PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim_mission)
  target_link_libraries(ldv_sim_mission PUBLIC ${LDV_APP_LIBS} nlohmann_json::nlohmann_json
                        PRIVATE ldv_options)
  list(APPEND LDV_APP_LIBS ldv_sim_mission)
endif()

file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
add_executable(ldv-bench ${bench_srcs})
target_link_libraries(ldv-bench PRIVATE ldv_options ldv_cli ${LDV_APP_LIBS})
target_compile_definitions(ldv-bench PRIVATE LDV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

file(GLOB engine_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine_cli/*.cpp)
add_executable(ldv-engine ${engine_srcs})
target_link_libraries(ldv-engine PRIVATE ldv_options ldv_cli ${LDV_APP_LIBS})
target_compile_definitions(ldv-engine PRIVATE LDV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(LDV_BUILD_GUI AND TARGET ldv_ui)
  file(GLOB ws_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/workstation/*.cpp)
  if(ws_srcs)
    add_executable(ldv-workstation ${ws_srcs})
    target_link_libraries(ldv-workstation PRIVATE ldv_options ldv_cli ldv_ui ${LDV_APP_LIBS})
    target_compile_definitions(ldv-workstation PRIVATE LDV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endif()
