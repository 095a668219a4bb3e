# grtc_sim_server: the state server as a library (in-process tests drive it on
# memq://), and grtc-sim, its thin main.
add_library(grtc_sim_server src/sim_server.cc)
target_include_directories(grtc_sim_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grtc_sim_server PUBLIC grtc_wire PRIVATE nlohmann_json::nlohmann_json)
grtc_warnings(grtc_sim_server)

add_executable(grtc-sim ${CMAKE_CURRENT_SOURCE_DIR}/../apps/grtc_sim_main.cc)
target_link_libraries(grtc-sim PRIVATE grtc_sim_server CLI11::CLI11)
grtc_warnings(grtc-sim)
set_target_properties(grtc-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/simulator)
