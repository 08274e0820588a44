# Installs the build into a fresh prefix and renders there: the installed binary finds its
# OpenImageIO module in PREFIX/lib/solidray (an EXR file is written), and a copy of the binary with
# no module beside it says what is missing (exit 3), never "unknown image format".
#   cmake -DBUILD=dir -DSCENE=file -DOUT=dir -P install.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${OUT}/prefix RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cmake --install failed with ${status}")
endif()
foreach(file bin/solidray lib/solidray/libsolidray_oiio.so share/doc/solidray/README.md)
  if(NOT EXISTS ${OUT}/prefix/${file})
    message(FATAL_ERROR "the install has no ${file}")
  endif()
endforeach()
# The environment of the tests points at the build folder: the installed binary must not need it.
set(ENV{SOLIDRAY_MODULE_DIR} "")
execute_process(COMMAND ${OUT}/prefix/bin/solidray render ${SCENE} --width 16 --height 12 --quiet -o ${OUT}/a.exr
                RESULT_VARIABLE status ERROR_VARIABLE err)
if(NOT status EQUAL 0 OR NOT EXISTS ${OUT}/a.exr)
  message(FATAL_ERROR "the installed binary did not write an EXR file (${status}): ${err}")
endif()
file(MAKE_DIRECTORY ${OUT}/alone)
file(COPY ${OUT}/prefix/bin/solidray DESTINATION ${OUT}/alone)
execute_process(COMMAND ${OUT}/alone/solidray render ${SCENE} --width 16 --height 12 --quiet -o ${OUT}/b.exr
                RESULT_VARIABLE status ERROR_VARIABLE err)
if(NOT status EQUAL 3 OR NOT err MATCHES "OpenImageIO module libsolidray_oiio.so")
  message(FATAL_ERROR "a binary without its module: expected exit 3 naming the module, got ${status}: ${err}")
endif()
execute_process(COMMAND ${OUT}/alone/solidray render ${SCENE} --width 16 --height 12 --quiet -o ${OUT}/c.png
                RESULT_VARIABLE status ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "a binary without its module cannot write PNG (${status}): ${err}")
endif()
message(STATUS "installed to ${OUT}/prefix; module found there, its absence named")
