# ctest helper: obscura-genvolume and obscura-pyramid end to end. A generated
# raw volume converts and the result verifies; a raw file shorter than its
# name says and bad arguments fail without writing anything (damaged pyramid
# files: tests/unit/PyramidTest.cpp).
# Usage: cmake -DGENVOLUME=... -DPYRAMID=... -DOUT=... -P CheckPyramidTools.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${GENVOLUME} --dims 70 50 40 --type uint16 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE raw ERROR_VARIABLE err)
string(STRIP "${raw}" raw)
if(NOT rc EQUAL 0 OR NOT raw MATCHES "synthetic_70x50x40_uint16\\.raw$")
    message(FATAL_ERROR "obscura-genvolume exited with ${rc}: ${raw} ${err}")
endif()
file(SIZE ${raw} bytes)
if(NOT bytes EQUAL 280000)
    message(FATAL_ERROR "${raw} holds ${bytes} bytes, expected 70*50*40*2")
endif()
execute_process(COMMAND ${PYRAMID} ${raw} ${OUT}/v.obpyr --brick 16
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "input 0\\.3 MB .* 4 levels, [0-9]+ bricks")
    message(FATAL_ERROR "obscura-pyramid exited with ${rc}: ${out} ${err}")
endif()
execute_process(COMMAND ${PYRAMID} --verify ${OUT}/v.obpyr RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "70x50x40 uint16, 4 levels.*intact")
    message(FATAL_ERROR "--verify of a fresh file: ${rc} ${out}")
endif()
# A raw file shorter than its name says is refused, and nothing is written.
file(WRITE ${OUT}/short_70x50x41_uint16.raw "")
execute_process(COMMAND ${PYRAMID} ${OUT}/short_70x50x41_uint16.raw ${OUT}/short.obpyr
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(rc EQUAL 0 OR EXISTS ${OUT}/short.obpyr)
    message(FATAL_ERROR "a raw file shorter than its name says was converted")
endif()
execute_process(COMMAND ${GENVOLUME} --dims 10 10 --out ${OUT}/bad.nrrd
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(rc EQUAL 0 OR EXISTS ${OUT}/bad.nrrd)
    message(FATAL_ERROR "obscura-genvolume with two dims exited with 0")
endif()
