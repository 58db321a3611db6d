# granvox: top-level build — header-only library targets, options, install/export, and subprojects.
cmake_minimum_required(VERSION 3.21)

project(granvox VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only C++20 library for granular media")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

# ---------------------------------------------------------------------------
# Options (tests/cli/examples/bench default ON only when granvox is the top-level project)
# ---------------------------------------------------------------------------
option(GRANVOX_BUILD_TESTS "Build the unit tests and register them with CTest" ${PROJECT_IS_TOP_LEVEL})
option(GRANVOX_BUILD_CLI "Build the granvox command-line tool (cli/)" ${PROJECT_IS_TOP_LEVEL})
option(GRANVOX_BUILD_EXAMPLES "Build the examples (examples/)" ${PROJECT_IS_TOP_LEVEL})
option(GRANVOX_BUILD_BENCH "Build the benchmarks (bench/)" ${PROJECT_IS_TOP_LEVEL})
option(GRANVOX_BUILD_PYTHON "Build the Python module (python/; needs pybind11-dev, python3-dev and numpy)" ${PROJECT_IS_TOP_LEVEL})
option(GRANVOX_WERROR "Treat warnings as errors in granvox's own targets" OFF)
option(GRANVOX_WITH_CHOLMOD "Provide granvox::cholmod (CHOLMOD's supernodal factorisation for linear response) where SuiteSparse is installed" ON)
option(GRANVOX_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANVOX_FUZZ "Build the fuzz harnesses (fuzz/; Clang's libFuzzer, with the sanitizers): tools/fuzz.sh" OFF)
option(GRANVOX_NATIVE "Compile granvox's own targets (and the compiled instances) for this machine's instruction set (-march=native): a build that runs only on CPUs like this one; measured against the portable default in docs/BENCHMARKS.md" OFF)
option(GRANVOX_QUICK_TESTS "Compile the tests marked QUICK (they run in seconds unoptimised) and the benchmarks at -O0: the check tree of scripts/test.sh" OFF)

# Default to an optimised build (no -march=native, no -ffast-math: CI may run on another CPU
# and the numerics must stay IEEE-conforming).
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug Release RelWithDebInfo MinSizeRel)" FORCE)
    set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

if(PROJECT_IS_TOP_LEVEL)
    set(CMAKE_CXX_EXTENSIONS OFF)          # -std=c++20, not gnu++20, for our own targets
    set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # for clangd / clang-tidy
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(granvoxHelpers)    # granvox_target_setup(), granvox_add_test(), sanitizer flags

# ---------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Spectra (header-only, on Eigen): Lanczos eigenvalues of sparse Hessians (elastic/).
find_package(spectra 1.0 REQUIRED)
# Header-only Boost (Math quadrature, Random distributions) is part of the core.
find_package(Boost 1.74 REQUIRED)

# FindHDF5's C component try-compiles a .c file, so the C language must be enabled for it.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Boost 1.74 REQUIRED COMPONENTS iostreams)
# program_options is for the CLI (Boost::program_options); looked up here so cli/ can just link it.
if(GRANVOX_BUILD_CLI)
    find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
endif()
find_package(nlohmann_json 3 REQUIRED)
# The Python module: pybind11 through CMake's FindPython, for the interpreter that has numpy
# (Debian's /usr/bin/python3; the python3 first on PATH may be another one without it).
if(GRANVOX_BUILD_PYTHON)
    if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
        set(Python_EXECUTABLE /usr/bin/python3)
    endif()
    find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

# ---------------------------------------------------------------------------
# Generated headers
# ---------------------------------------------------------------------------
set(GRANVOX_GENERATED_INCLUDE_DIR "${PROJECT_BINARY_DIR}/include")
configure_file("${PROJECT_SOURCE_DIR}/include/granvox/version.hpp.in"
               "${GRANVOX_GENERATED_INCLUDE_DIR}/granvox/version.hpp" @ONLY)

# ---------------------------------------------------------------------------
# granvox::granvox — the core; needs Eigen, header-only Boost and Spectra. No warning flags here: users must not get them.
# ---------------------------------------------------------------------------
add_library(granvox INTERFACE)
add_library(granvox::granvox ALIAS granvox)
target_compile_features(granvox INTERFACE cxx_std_20)
target_include_directories(granvox INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${GRANVOX_GENERATED_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(granvox INTERFACE Eigen3::Eigen Boost::headers Spectra::Spectra)

# ---------------------------------------------------------------------------
# granvox::io — readers/writers in include/granvox/io/ (HDF5, gzip via Boost.Iostreams, JSON).
# ---------------------------------------------------------------------------
add_library(granvox_io INTERFACE)
add_library(granvox::io ALIAS granvox_io)
set_target_properties(granvox_io PROPERTIES EXPORT_NAME io)
target_link_libraries(granvox_io INTERFACE
    granvox::granvox Boost::iostreams nlohmann_json::nlohmann_json)
# Imported targets give SYSTEM include dirs, so HDF5's headers cannot trip -Werror.
if(TARGET HDF5::HDF5)          # FindHDF5 (CMake >= 3.19)
    target_link_libraries(granvox_io INTERFACE HDF5::HDF5)
elseif(TARGET hdf5::hdf5)      # HDF5's own package config
    target_link_libraries(granvox_io INTERFACE hdf5::hdf5)
else()
    target_include_directories(granvox_io SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
    target_compile_definitions(granvox_io INTERFACE ${HDF5_DEFINITIONS})
    target_link_libraries(granvox_io INTERFACE ${HDF5_LIBRARIES})
endif()

# ---------------------------------------------------------------------------
# granvox::cholmod (optional) — CHOLMOD's supernodal LL^T for linear response
# (linalg/factorisation.hpp): defines GRANVOX_HAVE_CHOLMOD and links libcholmod. Only programs
# that link it pay for it; granvox's own programs do when it exists (granvox_target_setup).
# CHOLMOD is as fast as its BLAS: scripts/setup.sh installs OpenBLAS (serial) with it.
# ---------------------------------------------------------------------------
if(GRANVOX_WITH_CHOLMOD)
    find_path(GRANVOX_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse)
    find_library(GRANVOX_CHOLMOD_LIB cholmod)
    if(GRANVOX_CHOLMOD_INCLUDE AND GRANVOX_CHOLMOD_LIB)
        add_library(granvox_cholmod INTERFACE)
        add_library(granvox::cholmod ALIAS granvox_cholmod)
        set_target_properties(granvox_cholmod PROPERTIES EXPORT_NAME cholmod)
        target_compile_definitions(granvox_cholmod INTERFACE GRANVOX_HAVE_CHOLMOD)
        target_include_directories(granvox_cholmod SYSTEM INTERFACE "${GRANVOX_CHOLMOD_INCLUDE}")
        target_link_libraries(granvox_cholmod INTERFACE granvox::granvox "${GRANVOX_CHOLMOD_LIB}")
        message(STATUS "granvox: CHOLMOD found (${GRANVOX_CHOLMOD_LIB}): granvox::cholmod provided")
    else()
        message(STATUS "granvox: CHOLMOD not found: linear response uses Eigen's simplicial LDL^T only")
    endif()
endif()

# ---------------------------------------------------------------------------
# Install + export (share/cmake/granvox: header-only, so architecture-independent)
# ---------------------------------------------------------------------------
set(GRANVOX_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/granvox")

install(TARGETS granvox EXPORT granvoxTargets)
install(TARGETS granvox_io EXPORT granvoxIoTargets)
if(TARGET granvox_cholmod)
    install(TARGETS granvox_cholmod EXPORT granvoxCholmodTargets)
    install(EXPORT granvoxCholmodTargets NAMESPACE granvox:: DESTINATION "${GRANVOX_INSTALL_CMAKEDIR}")
endif()
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
        PATTERN "*.in" EXCLUDE)
install(FILES "${GRANVOX_GENERATED_INCLUDE_DIR}/granvox/version.hpp"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/granvox")
install(EXPORT granvoxTargets NAMESPACE granvox:: DESTINATION "${GRANVOX_INSTALL_CMAKEDIR}")
install(EXPORT granvoxIoTargets NAMESPACE granvox:: DESTINATION "${GRANVOX_INSTALL_CMAKEDIR}")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/granvoxConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/granvoxConfig.cmake"
    INSTALL_DESTINATION "${GRANVOX_INSTALL_CMAKEDIR}")
# 0.x: a minor bump may break the API, so only the same major.minor is compatible.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/granvoxConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${PROJECT_BINARY_DIR}/granvoxConfig.cmake"
              "${PROJECT_BINARY_DIR}/granvoxConfigVersion.cmake"
        DESTINATION "${GRANVOX_INSTALL_CMAKEDIR}")

# ---------------------------------------------------------------------------
# Formatting helpers (not part of the default build): `cmake --build build --target format`
# ---------------------------------------------------------------------------
find_program(GRANVOX_CLANG_FORMAT NAMES clang-format clang-format-14)
if(PROJECT_IS_TOP_LEVEL AND GRANVOX_CLANG_FORMAT)
    file(GLOB_RECURSE _granvox_format_files CONFIGURE_DEPENDS
         "${PROJECT_SOURCE_DIR}/include/*.hpp" "${PROJECT_SOURCE_DIR}/tests/*.cpp"
         "${PROJECT_SOURCE_DIR}/tests/*.hpp" "${PROJECT_SOURCE_DIR}/cli/*.cpp"
         "${PROJECT_SOURCE_DIR}/cli/*.hpp" "${PROJECT_SOURCE_DIR}/examples/*.cpp"
         "${PROJECT_SOURCE_DIR}/bench/*.cpp" "${PROJECT_SOURCE_DIR}/python/*.cpp"
         "${PROJECT_SOURCE_DIR}/python/*.hpp")
    if(_granvox_format_files)
        add_custom_target(format COMMAND "${GRANVOX_CLANG_FORMAT}" -i ${_granvox_format_files}
                          WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" VERBATIM)
        add_custom_target(check-format
                          COMMAND "${GRANVOX_CLANG_FORMAT}" --dry-run --Werror ${_granvox_format_files}
                          WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" VERBATIM)
    endif()
endif()

# ---------------------------------------------------------------------------
# Subprojects, each only if present. tests/ comes last so that it can see the granvox_cli target.
# ---------------------------------------------------------------------------
if(GRANVOX_BUILD_TESTS)
    enable_testing()
endif()
# The compiled instances every program of the project links (instances.hpp).
option(GRANVOX_BUILD_INSTANCES "Compile the heavy templates once for the project's programs (src/)" ${PROJECT_IS_TOP_LEVEL})
if(GRANVOX_BUILD_INSTANCES)
    add_subdirectory(src)
endif()
if(GRANVOX_BUILD_CLI AND EXISTS "${PROJECT_SOURCE_DIR}/cli/CMakeLists.txt")
    add_subdirectory(cli)
endif()
if(GRANVOX_BUILD_PYTHON)
    add_subdirectory(python)
endif()
if(GRANVOX_BUILD_EXAMPLES AND EXISTS "${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt")
    add_subdirectory(examples)
endif()
if(GRANVOX_BUILD_BENCH AND EXISTS "${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt")
    add_subdirectory(bench)
endif()
if(GRANVOX_BUILD_TESTS AND EXISTS "${PROJECT_SOURCE_DIR}/tests/CMakeLists.txt")
    add_subdirectory(tests)
endif()
if(GRANVOX_FUZZ)
    add_subdirectory(fuzz)
endif()

# Where the CLI binary landed, for scripts/main.sh (whatever cli/ sets as its output directory).
if(TARGET granvox_cli AND NOT CMAKE_CONFIGURATION_TYPES)
    file(GENERATE OUTPUT "${PROJECT_BINARY_DIR}/granvox_cli_path.txt"
         CONTENT "$<TARGET_FILE:granvox_cli>\n")
endif()
