# cmake -P script behind the ctest install/consumer: install the build tree into a fresh prefix,
# then configure, build and run tests/consumer against it. Fails on any error.
#
# Inputs (-D): GRANVOX_BUILD_DIR, CONSUMER_SOURCE_DIR, WORK_DIR, and optionally CONFIG,
#              GENERATOR, CXX_COMPILER, C_COMPILER; PYTHON and PYTHON_DIR (the interpreter and
#              the module's directory under the prefix) when the Python module was built, and
#              PYTHON_PRELOAD (the sanitizer runtime the interpreter needs for an instrumented
#              module; empty otherwise).
cmake_minimum_required(VERSION 3.21)

foreach(_var GRANVOX_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR)
    if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
        message(FATAL_ERROR "granvoxInstallTest: -D${_var}=... is required")
    endif()
endforeach()
if(NOT CONFIG)
    set(CONFIG Release)
endif()

set(_prefix "${WORK_DIR}/prefix")
set(_build "${WORK_DIR}/consumer-build")

# Run one command, echo it, and stop with its output on failure.
function(_run)
    string(REPLACE ";" " " _pretty "${ARGN}")
    message(STATUS "install/consumer: ${_pretty}")
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0)
        message(FATAL_ERROR "install/consumer: command failed (${_rc}): ${_pretty}")
    endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# 1. Install exactly what `cmake --install` would give a user.
_run("${CMAKE_COMMAND}" --install "${GRANVOX_BUILD_DIR}" --prefix "${_prefix}" --config "${CONFIG}")
foreach(_f include/granvox/version.hpp share/cmake/granvox/granvoxConfig.cmake
           share/cmake/granvox/granvoxConfigVersion.cmake share/cmake/granvox/granvoxTargets.cmake
           share/cmake/granvox/granvoxIoTargets.cmake)
    if(NOT EXISTS "${_prefix}/${_f}")
        message(FATAL_ERROR "install/consumer: ${_f} missing from the installed tree")
    endif()
endforeach()

# 1b. The Python module: installed under the prefix, and imported from there by the interpreter
#     it was built for (from outside the source and build trees; with the sanitizer runtime
#     preloaded where the tree is instrumented).
if(PYTHON)
    set(_module_dir "${_prefix}/${PYTHON_DIR}")
    file(GLOB _module "${_module_dir}/granvox*.so")
    if(NOT _module)
        message(FATAL_ERROR "install/consumer: the Python module is missing from ${_module_dir}")
    endif()
    set(_preload "")
    if(PYTHON_PRELOAD)
        set(_preload "LD_PRELOAD=${PYTHON_PRELOAD}" "ASAN_OPTIONS=detect_leaks=0")
    endif()
    execute_process(COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${_module_dir}" ${_preload}
                            "${PYTHON}" -c
                            "import granvox; print(granvox.__file__); print(granvox.anisotropy([[2, 1, 0], [1, 2, 0], [0, 0, 0.5]])['A_G'])"
                    WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE _rc OUTPUT_VARIABLE _out
                    ERROR_VARIABLE _err)
    file(REAL_PATH "${_module_dir}" _module_dir_real)
    string(FIND "${_out}" "${_module_dir_real}/" _at)
    if(NOT _rc EQUAL 0 OR NOT _at EQUAL 0)
        message(FATAL_ERROR "install/consumer: import granvox from ${_module_dir} failed "
                            "(${_rc}): ${_out}${_err}")
    endif()
    message(STATUS "install/consumer: Python module imported from ${_module_dir}")
endif()

# 2. Configure the consumer against that prefix only: no user/system package registries, and
#    with a clean set of flags (nothing of granvox's warnings or sanitizers).
set(_configure "${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE_DIR}" -B "${_build}"
    "-DCMAKE_PREFIX_PATH=${_prefix}" "-DCMAKE_BUILD_TYPE=${CONFIG}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
    -DCMAKE_CXX_FLAGS= -DCMAKE_EXE_LINKER_FLAGS= -DGRANVOX_CONSUMER_IO=ON)
if(GENERATOR)
    list(APPEND _configure -G "${GENERATOR}")
endif()
if(CXX_COMPILER)
    list(APPEND _configure "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(C_COMPILER)
    list(APPEND _configure "-DCMAKE_C_COMPILER=${C_COMPILER}")
endif()
_run(${_configure})

# The package must have come from the fresh prefix, not from somewhere else on the machine.
file(STRINGS "${_build}/CMakeCache.txt" _granvox_dir REGEX "^granvox_DIR:")
string(REGEX REPLACE "^granvox_DIR:[A-Z]*=" "" _granvox_dir "${_granvox_dir}")
file(REAL_PATH "${_prefix}" _prefix_real)
file(REAL_PATH "${_granvox_dir}" _granvox_dir_real)
string(FIND "${_granvox_dir_real}/" "${_prefix_real}/" _pos)
if(NOT _pos EQUAL 0)
    message(FATAL_ERROR "install/consumer: granvox was found in '${_granvox_dir}', "
                        "not in the test prefix '${_prefix}'")
endif()

# 3. Build and run.
_run("${CMAKE_COMMAND}" --build "${_build}" --config "${CONFIG}")
foreach(_exe granvox_consumer granvox_consumer_io)
    set(_path "${_build}/${_exe}")
    if(NOT EXISTS "${_path}" AND EXISTS "${_build}/${CONFIG}/${_exe}")   # multi-config generators
        set(_path "${_build}/${CONFIG}/${_exe}")
    endif()
    _run("${_path}")
endforeach()
message(STATUS "install/consumer: OK")
