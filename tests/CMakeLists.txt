# granvox tests: one doctest executable per tests/**/*.test.cpp, shell tests, and the install check.
find_package(doctest 2.4 REQUIRED)

# The doctest main is compiled once and linked into every test executable.
add_library(granvox_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(granvox_doctest_main PUBLIC doctest::doctest)
granvox_target_setup(granvox_doctest_main)

# --- C++ unit tests: tests/<dir>/<name>.test.cpp -> ctest "<dir>/<name>", exe test_<dir>_<name>
file(GLOB_RECURSE _granvox_cpp_tests CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*.test.cpp")
list(SORT _granvox_cpp_tests)
set(_granvox_test_names "")
# Tests that run in seconds when their own code is unoptimised (measured: each under 10 s with
# ASan/UBSan at -O0, docs/BENCHMARKS.md "Compile time and CI"); the check tree (GRANVOX_QUICK_TESTS)
# compiles them at -O0. The others spend their time in code they instantiate themselves.
set(_granvox_quick_tests
    boundary/periodic core/enum_names elastic/crystal elastic/factorisation
    elastic/strain_derivatives energy/pair_term io/crystal_db io/hdf5 io/matrix_lines io/packing
    minimize/allocation minimize/contract packing/contacts packing/design packing/rearrangements
    potential/pair_potential
    tensor/voigt)
foreach(_src IN LISTS _granvox_cpp_tests)
    if(_src MATCHES "^consumer/")
        continue()   # the downstream project is built by install/consumer, not here
    endif()
    string(REGEX REPLACE "\\.test\\.cpp$" "" _name "${_src}")
    # These two compile their own variant of the library (CHOLMOD undefined; Eigen's allocation
    # check armed), so they must not link the compiled instances.
    set(_options "")
    if(_name STREQUAL "elastic/without_cholmod" OR _name STREQUAL "minimize/allocation")
        list(APPEND _options NO_INSTANCES)
    endif()
    if(_name IN_LIST _granvox_quick_tests)
        list(APPEND _options QUICK)
    endif()
    granvox_add_test(NAME "${_name}" SOURCES "${_src}" ${_options})
    list(APPEND _granvox_test_names "${_name}")
endforeach()
foreach(_name IN LISTS _granvox_quick_tests)
    if(NOT _name IN_LIST _granvox_test_names)
        message(FATAL_ERROR "tests/CMakeLists.txt: QUICK test ${_name} does not exist")
    endif()
endforeach()

# --- Shell tests: tests/<dir>/<name>.test.sh -> ctest "<dir>/<name>" ("<dir>/<name>.sh" if a
# C++ test already has that name), run as `bash <file>` from the repo root with GRANVOX_BIN set
# to the CLI binary. Without the granvox_cli target they are registered but DISABLED. A script
# may also skip itself by exiting with 77.
granvox_test_environment(_granvox_env)
file(GLOB_RECURSE _granvox_sh_tests CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*.test.sh")
list(SORT _granvox_sh_tests)
foreach(_src IN LISTS _granvox_sh_tests)
    string(REGEX REPLACE "\\.test\\.sh$" "" _name "${_src}")
    if(_name IN_LIST _granvox_test_names)
        string(APPEND _name ".sh")
    endif()
    add_test(NAME "${_name}" COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/${_src}"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    set_tests_properties("${_name}" PROPERTIES
        ENVIRONMENT "${_granvox_env}" TIMEOUT 600 SKIP_RETURN_CODE 77 LABELS "shell")
    if(NOT TARGET granvox_cli)
        set_tests_properties("${_name}" PROPERTIES DISABLED TRUE)
    endif()
    list(APPEND _granvox_test_names "${_name}")
endforeach()

# --- install/consumer: install this build tree into a fresh prefix, then configure, build and
# run the downstream project tests/consumer against it (it gets none of our warning/sanitizer
# flags: it is a separate CMake project).
add_test(NAME install/consumer
    COMMAND "${CMAKE_COMMAND}"
            "-DGRANVOX_BUILD_DIR=${PROJECT_BINARY_DIR}"
            "-DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer"
            "-DWORK_DIR=${PROJECT_BINARY_DIR}/install-test"
            "-DCONFIG=$<CONFIG>"
            "-DGENERATOR=${CMAKE_GENERATOR}"
            "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
            "-DC_COMPILER=${CMAKE_C_COMPILER}"
            -P "${PROJECT_SOURCE_DIR}/cmake/granvoxInstallTest.cmake")
set_tests_properties(install/consumer PROPERTIES TIMEOUT 900 LABELS "install")
