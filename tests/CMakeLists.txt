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
    boundary/periodic core/allocator core/enum_names elastic/crystal linalg/factorisation
    elastic/strain_derivatives energy/pair_term io/crystal_db io/hdf5 io/matrix_lines io/packing
    minimize/allocation minimize/contract analysis/contacts packing/design packing/rearrangements
    potential/pair_potential
    tensor/elastic_inversion tensor/voigt)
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

set(_asan_runtime "")
# --- Python: the pytest suites tests/python/test_<name>.py -> ctest "python/<name>", run with
# the module of this tree (PYTHONPATH) and its CLI (GRANVOX_BIN), which they compare it with. In
# the sanitizer tree the interpreter is not instrumented: the ASan runtime is preloaded, leak
# checking is off (the interpreter keeps its own allocations to the end) and the quarantine of
# freed memory small (test_runtime measures the resident memory over 10^4 calls).
if(TARGET granvox_python)
    set(_granvox_py_env ${_granvox_env} "PYTHONPATH=$<TARGET_FILE_DIR:granvox_python>"
        "PYTHONDONTWRITEBYTECODE=1"
        "GRANVOX_PYTHON_SITE=${CMAKE_INSTALL_PREFIX}/${GRANVOX_PYTHON_INSTALL_DIR}")
    if(GRANVOX_SANITIZE)
        if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
            set(_asan_name libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so)
        else()
            set(_asan_name libasan.so)
        endif()
        execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=${_asan_name}
                        OUTPUT_VARIABLE _asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
        list(APPEND _granvox_py_env "LD_PRELOAD=${_asan_runtime}"
             "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:quarantine_size_mb=16")
    endif()
    file(GLOB _granvox_py_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py")
    foreach(_src IN LISTS _granvox_py_tests)
        get_filename_component(_stem "${_src}" NAME_WE)
        string(REGEX REPLACE "^test_" "python/" _name "${_stem}")
        add_test(NAME "${_name}"
                 COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${_src}"
                 WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
        set_tests_properties("${_name}" PROPERTIES
            ENVIRONMENT "${_granvox_py_env}" TIMEOUT 600 LABELS "python")
    endforeach()
endif()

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
            "-DPYTHON=$<$<TARGET_EXISTS:granvox_python>:${Python_EXECUTABLE}>"
            "-DPYTHON_DIR=${GRANVOX_PYTHON_INSTALL_DIR}"
            "-DPYTHON_PRELOAD=${_asan_runtime}"
            -P "${PROJECT_SOURCE_DIR}/cmake/granvoxInstallTest.cmake")
set_tests_properties(install/consumer PROPERTIES TIMEOUT 900 LABELS "install")


# --- The fuzz harnesses (fuzz/harnesses.cpp) built with this compiler and replayed on their
# corpus (fuzz/corpus/<target>/: seeds and inputs that once failed) -> ctest "fuzz/<target>".
# HDF5 1.10 leaks its structures of a file it refuses (docs/FUZZING.md): no leak check there.
if(GRANVOX_BUILD_CLI)
    add_executable(fuzz_replay "${PROJECT_SOURCE_DIR}/fuzz/harnesses.cpp"
                               "${PROJECT_SOURCE_DIR}/fuzz/replay.cpp")
    target_include_directories(fuzz_replay PRIVATE "${PROJECT_SOURCE_DIR}/cli")
    target_link_libraries(fuzz_replay PRIVATE granvox::io Boost::program_options)
    granvox_target_setup(fuzz_replay NO_INSTANCES QUICK)
    foreach(_target config matrix_lines grain_lines hdf5 formats)
        add_test(NAME "fuzz/${_target}"
                 COMMAND fuzz_replay "${_target}" "${PROJECT_SOURCE_DIR}/fuzz/corpus/${_target}")
        set_tests_properties("fuzz/${_target}" PROPERTIES LABELS unit)
    endforeach()
    set_tests_properties(fuzz/hdf5 PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
