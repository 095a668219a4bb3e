# Message types (package grtc_msgs). The distributed system (issue 4) adds the
# rest; today only the header every message will carry.
file(GLOB GRTC_LCM_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.lcm")
grtc_lcm_types(grtc_lcmtypes ${GRTC_LCM_FILES})
