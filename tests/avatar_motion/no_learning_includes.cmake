# Fails when a file of the motion runtime (DIR = src/avatar/motion) includes a learning header:
# the runtime must build and link without src/avatar/learning.
file(GLOB files ${DIR}/*.h ${DIR}/*.cpp)
set(bad "")
foreach(f IN LISTS files)
  file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"(avatar/learning|app)/")
  if(lines)
    list(APPEND bad "${f}: ${lines}")
  endif()
endforeach()
if(bad)
  list(JOIN bad "\n" msg)
  message(FATAL_ERROR "the motion runtime includes learning or app headers:\n${msg}")
endif()
