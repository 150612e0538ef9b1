# Writes OUT: a header with the simulator's version, the SHA-256 of its sources, scenarios and
# world model (LIST: a file naming them, one per line), so a clip cache knows when the simulator
# changed.
file(STRINGS "${LIST}" SOURCES)
set(all "")
foreach(f IN LISTS SOURCES)
  file(SHA256 "${f}" h)
  string(APPEND all "${h}")
endforeach()
string(SHA256 version "${all}")
string(SUBSTRING "${version}" 0 16 version)
set(text "#pragma once\n// Generated: the SHA-256 of the simulator's sources (components/sim/version.cmake).\n#define MILEPOST_SIM_VERSION \"${version}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${text}")
