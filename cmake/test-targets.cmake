# Prints (one per line) the build targets that the tests in a ctest JSON listing run:
# the file names of every path under the build folder in the tests' commands (the test
# executables, and binaries passed as arguments such as -DBIN=.../attentiond). The CI's
# sanitizer stages build only these (tools/test-all.sh): tools that no test of the stage
# runs (attention-eval, attention-train, benchmarks, the heavy tests' executables) are not
# compiled there. A test that needs another binary at run time depends on it in CMake
# (add_dependencies), so building the test builds it. Usage:
#   ctest --preset asan -LE 'heavy|eval' --show-only=json-v1 > tests.json
#   cmake -DJSON=tests.json -DBUILD_DIR=build/asan -P cmake/test-targets.cmake
file(READ ${JSON} doc)
get_filename_component(build ${BUILD_DIR} ABSOLUTE)
string(JSON n LENGTH "${doc}" tests)
set(names "")
if(n GREATER 0)
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON has ERROR_VARIABLE err GET "${doc}" tests ${i} command)
    if(err)
      continue()
    endif()
    string(JSON m LENGTH "${doc}" tests ${i} command)
    math(EXPR mlast "${m} - 1")
    foreach(k RANGE ${mlast})
      string(JSON arg GET "${doc}" tests ${i} command ${k})
      string(REGEX MATCHALL "${build}/[^ ;=]+" paths "${arg}")
      foreach(p IN LISTS paths)
        get_filename_component(f ${p} NAME)
        list(APPEND names ${f})
      endforeach()
    endforeach()
  endforeach()
endif()
list(REMOVE_DUPLICATES names)
list(SORT names)
foreach(f IN LISTS names)
  message(NOTICE "${f}")
endforeach()
