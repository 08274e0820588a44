# Renders SCENE with `--accel bvh` and with `--accel grid` and fails unless the two PNG files are
# byte for byte the same (same pixels: the encoder is deterministic).
#   cmake -DSOLIDRAY=bin -DSCENE=file -DOUT=dir [-DDEFINE=NAME=VALUE] -P same_image.cmake
file(MAKE_DIRECTORY ${OUT})
set(extra "")
if(DEFINE)
  set(extra -D ${DEFINE})
endif()
foreach(accel bvh grid)
  execute_process(
    COMMAND ${SOLIDRAY} render ${SCENE} ${extra} --width 160 --height 120 --threads 2 --quiet
            --accel ${accel} -o ${OUT}/${accel}.png
    RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "solidray render --accel ${accel} failed with ${status}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/bvh.png ${OUT}/grid.png RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "--accel grid gives another image than --accel bvh: ${OUT}/bvh.png vs ${OUT}/grid.png")
endif()
message(STATUS "same image: ${OUT}/bvh.png and ${OUT}/grid.png")
