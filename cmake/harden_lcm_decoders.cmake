# Run as: cmake -DLCMGEN_DIR=<dir> -P harden_lcm_decoders.cmake
#
# LCM 1.3.1's generated C++ decoders resize a vector to a length field read
# from the datagram before checking that many bytes exist: one malformed
# datagram can demand gigabytes (toolchain.md). Every element takes at least
# one byte, so a length larger than the bytes left is malformed: insert that
# check before every resize. String lengths get a lower bound too. lcmtypes/README.md documents this.
file(GLOB_RECURSE headers "${LCMGEN_DIR}/*.hpp")
foreach(header IN LISTS headers)
  file(READ "${header}" text)
  string(REGEX REPLACE
    "([ \t]*)(this->[A-Za-z0-9_]+(\\[a[0-9]+\\])*\\.resize\\((this->[A-Za-z0-9_]+)\\);)"
    "\\1if (\\4 < 0 || \\4 > maxlen - pos) return -1;  // grtc: bounded length\n\\1\\2"
    hardened "${text}")
  # Strings: the generated check lets a length <= 0 through; -2^31 then wraps
  # to a 2 GB copy past the datagram. A string's length counts its NUL: >= 1.
  string(REGEX REPLACE
    "if\\((__[A-Za-z0-9_]+_len__|__elem_len) > maxlen - pos\\) return -1;"
    "if (\\1 <= 0 || \\1 > maxlen - pos) return -1;  // grtc: bounded string length"
    hardened "${hardened}")
  if(NOT hardened STREQUAL text)
    file(WRITE "${header}" "${hardened}")
  endif()
endforeach()
