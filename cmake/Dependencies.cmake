# Imported targets for the Debian packages GRTC builds on.
# Each block works around a packaging pitfall seen on a fresh bookworm machine
# (../shared/design/toolchain.md): we never trust the upstream config blindly.

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# libsodium (libsodium-dev): the lab key's message authentication (crypto_auth,
# HMAC-SHA512-256), linked privately by grtc_bus only. Debian ships a .pc file
# and no CMake config.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(Threads REQUIRED)

# --- OMPL: the config exports variables, no target, and lists Boost dev links
# (libboost_serialization.so ...) that libompl-dev does not install. libompl.so
# already links the Boost runtimes, so we keep only the entries that exist.
find_package(ompl REQUIRED)
set(GRTC_OMPL_LIBS "")
foreach(lib IN LISTS OMPL_LIBRARIES)
  if(EXISTS "${lib}")
    list(APPEND GRTC_OMPL_LIBS "${lib}")
  endif()
endforeach()
add_library(grtc_ompl INTERFACE)
target_include_directories(grtc_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(grtc_ompl INTERFACE ${GRTC_OMPL_LIBS})
add_library(grtc::ompl ALIAS grtc_ompl)

# --- MuJoCo: the config needs OpenGL and libqhull dev packages we do not use.
find_package(mujoco QUIET)
if(TARGET mujoco::mujoco)
  add_library(grtc_mujoco INTERFACE)
  target_link_libraries(grtc_mujoco INTERFACE mujoco::mujoco)
else()
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  find_library(MUJOCO_LIBRARY mujoco REQUIRED)
  add_library(grtc_mujoco INTERFACE)
  target_include_directories(grtc_mujoco SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(grtc_mujoco INTERFACE ${MUJOCO_LIBRARY})
endif()
add_library(grtc::mujoco ALIAS grtc_mujoco)

# --- LCM: Debian ships no CMake config and no lcm_wrap_types.
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)
add_library(grtc_lcm INTERFACE)
target_include_directories(grtc_lcm SYSTEM INTERFACE ${LCM_INCLUDE_DIR})
target_link_libraries(grtc_lcm INTERFACE ${LCM_LIBRARY})
add_library(grtc::lcm ALIAS grtc_lcm)

# grtc_lcm_types(<target> <files...>): runs lcm-gen over all files at once into
# the build tree and exposes the header-only result as an INTERFACE target.
function(grtc_lcm_types target)
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/lcmgen")
  set(headers "")
  foreach(lcm_file IN LISTS ARGN)
    file(STRINGS "${lcm_file}" pkg_line REGEX "^package ")
    string(REGEX MATCH "^package ([a-zA-Z0-9_]+)" _ "${pkg_line}")
    set(pkg "${CMAKE_MATCH_1}")
    get_filename_component(type_name "${lcm_file}" NAME_WE)
    list(APPEND headers "${out_dir}/${pkg}/${type_name}.hpp")
  endforeach()
  add_custom_command(
    OUTPUT ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${out_dir}"
    COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath "${out_dir}" ${ARGN}
    COMMAND ${CMAKE_COMMAND} -DLCMGEN_DIR=${out_dir} -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/harden_lcm_decoders.cmake
    DEPENDS ${ARGN} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/harden_lcm_decoders.cmake
    COMMENT "lcm-gen: generating C++ types"
    VERBATIM)
  add_custom_target(${target}_gen DEPENDS ${headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_gen)
  target_include_directories(${target} SYSTEM INTERFACE "${out_dir}")
  target_link_libraries(${target} INTERFACE grtc::lcm)
endfunction()

# --- 3D view (grtc_render3d, grtc-viewer): only headers at build time. The
# headless GL libraries (libEGL.so.1 with Mesa's surfaceless platform,
# libOSMesa.so.8) are opened at run time, and MuJoCo loads its GL entry points
# itself (libmujoco.so links no GL), so a machine without them builds and runs
# everything but the 3D view. GLFW (libglfw3-dev) is linked by grtc-viewer only.
find_path(EGL_INCLUDE_DIR EGL/egl.h REQUIRED)     # libegl-dev
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)  # libosmesa6-dev
find_package(glfw3 3.3 REQUIRED)                  # target glfw
