# grtc_msgs.jar: the message types (../*.lcm) as Java classes, for lcm-spy and
# lcm-logplayer-gui (scripts/spy.sh; docs/distributed.md, "Watching the bus
# with lcm-spy"). Optional: built only when a JDK (javac, jar), lcm.jar
# (Debian liblcm-java) and lcm-gen are found; the C++ build never needs Java.
#
# Part of the main build (lcmtypes/CMakeLists.txt), and also a project of its
# own so that scripts/spy.sh can build the jar on an operator's laptop that
# has none of the C++ dependencies: cmake -S lcmtypes/java -B DIR.
cmake_minimum_required(VERSION 3.18)
if(NOT DEFINED PROJECT_NAME)
  project(grtc_msgs_java NONE)
endif()

find_package(Java COMPONENTS Development QUIET)
find_file(GRTC_LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
find_program(LCM_GEN lcm-gen)

set(GRTC_MSGS_JAR "" CACHE INTERNAL "grtc_msgs.jar, if built")
if(NOT Java_JAVAC_EXECUTABLE OR NOT Java_JAR_EXECUTABLE OR NOT GRTC_LCM_JAR OR NOT LCM_GEN)
  message(STATUS "grtc_msgs.jar (lcm-spy types) not built: needs javac and jar (default-jdk-headless), "
                 "lcm.jar (liblcm-java) and lcm-gen (liblcm-bin)")
  return()
endif()

file(GLOB lcm_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_LIST_DIR}/../*.lcm")
set(src_dir "${CMAKE_CURRENT_BINARY_DIR}/java-src")
set(class_dir "${CMAKE_CURRENT_BINARY_DIR}/java-classes")
set(jar "${CMAKE_CURRENT_BINARY_DIR}/grtc_msgs.jar")
set(sources "")
foreach(lcm_file IN LISTS lcm_files)
  get_filename_component(type_name "${lcm_file}" NAME_WE)
  list(APPEND sources "${src_dir}/grtc_msgs/${type_name}.java")
endforeach()

# One command from .lcm to .jar: stale classes of a removed type must not
# survive in the jar (lcm-spy would show a type that is no longer sent).
add_custom_command(
  OUTPUT ${jar} ${sources}
  COMMAND ${CMAKE_COMMAND} -E rm -rf "${src_dir}" "${class_dir}"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${src_dir}" "${class_dir}"
  COMMAND ${LCM_GEN} --java --jpath "${src_dir}" ${lcm_files}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp "${GRTC_LCM_JAR}" -d "${class_dir}" ${sources}
  COMMAND ${Java_JAR_EXECUTABLE} cf "${jar}" -C "${class_dir}" .
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen --java, javac, jar: grtc_msgs.jar for lcm-spy"
  VERBATIM)
add_custom_target(grtc_msgs_jar ALL DEPENDS ${jar})
set(GRTC_MSGS_JAR "${jar}" CACHE INTERNAL "grtc_msgs.jar, if built")
message(STATUS "grtc_msgs.jar (lcm-spy types): ${jar}")
