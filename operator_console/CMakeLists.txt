# grtc_console: the operator console's model and map (no terminal), its node on the bus, the
# ncurses TUI and the scripted driver; grtc-console: the process (docs/console.md).
find_package(Curses REQUIRED)

add_library(grtc_console
  src/console_model.cc
  src/map_view.cc
  src/script_runner.cc
  src/console_node.cc
  src/console_input.cc
  src/change_report.cc)
target_include_directories(grtc_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_console PUBLIC grtc_wire grtc_planner grtc_sim fmt::fmt PRIVATE grtc_render3d)
grtc_warnings(grtc_console)

add_library(grtc_console_tui src/tui.cc)
target_include_directories(grtc_console_tui SYSTEM PRIVATE ${CURSES_INCLUDE_DIRS})
target_link_libraries(grtc_console_tui PUBLIC grtc_console PRIVATE ${CURSES_LIBRARIES})
grtc_warnings(grtc_console_tui)

add_executable(grtc-console apps/grtc_console_main.cc)
target_link_libraries(grtc-console PRIVATE grtc_console grtc_console_tui CLI11::CLI11)
grtc_warnings(grtc-console)
