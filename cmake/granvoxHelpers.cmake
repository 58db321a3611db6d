# granvox build helpers: warning/sanitizer setup for the project's own targets and granvox_add_test().
include_guard(GLOBAL)

# Warnings for granvox's own targets only (tests, cli, examples, bench) — never put on the
# granvox/granvox_io INTERFACE targets, so users of the library do not inherit them.
set(GRANVOX_WARNING_FLAGS
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
    -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)

# AddressSanitizer, and of UndefinedBehaviorSanitizer the checks ASan does not already make:
# integer overflow, shifts, division by zero, float-to-int overflow, array bounds, bool/enum
# values, missing returns, unreachable code. Its memory checks (null, object-size,
# pointer-overflow, alignment) and vptr are left out: ASan finds the memory errors they would,
# a misaligned Eigen object cannot arise with C++17's aligned new, granvox has no polymorphic
# class hierarchy, and those five checks cost 60 % more compile time at -O1 (a test translation
# unit: 16.5 s plain, 23 s ASan, 25 s with these checks, 40 s with all of -fsanitize=undefined;
# docs/BENCHMARKS.md, "Compile time and CI").
set(GRANVOX_SANITIZER_FLAGS
    -fsanitize=address,undefined -fno-sanitize=null,object-size,pointer-overflow,alignment,vptr
    -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The sanitizers go on every target built in this project's directories (compile + link), so
# that nothing in the build is half-instrumented. Downstream projects never see them.
if(GRANVOX_SANITIZE)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        message(FATAL_ERROR "GRANVOX_SANITIZE needs GCC or Clang (have ${CMAKE_CXX_COMPILER_ID})")
    endif()
    add_compile_options(${GRANVOX_SANITIZER_FLAGS})
    add_link_options(${GRANVOX_SANITIZER_FLAGS})
endif()

# granvox_target_setup(<target> [NO_INSTANCES] [QUICK])
#   Put the project's warning flags (and -Werror when GRANVOX_WERROR) on one of granvox's own
#   compiled targets, and link the compiled instances (src/, include/granvox/instances.hpp) unless
#   NO_INSTANCES. Call it for every executable/library in src/, tests/, cli/, examples/, bench/.
#   QUICK: the target's own code is glue whose heavy calls go to the compiled instances, so with
#   GRANVOX_QUICK_TESTS (the check tree) it is compiled at -O0, about twice as fast to build. Not
#   for programs that call the scenes' inline members in their hot loops: their -O0 copies win at
#   link time over the instances' (docs/BENCHMARKS.md, "Compile time and CI").
function(granvox_target_setup target)
    cmake_parse_arguments(PARSE_ARGV 1 ARG "NO_INSTANCES;QUICK" "" "")
    if(NOT TARGET "${target}")
        message(FATAL_ERROR "granvox_target_setup: no target named '${target}'")
    endif()
    get_target_property(_type "${target}" TYPE)
    if(_type STREQUAL "INTERFACE_LIBRARY")
        message(FATAL_ERROR "granvox_target_setup: '${target}' is an INTERFACE target; "
                            "warnings must not propagate to users")
    endif()
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        set(_flags ${GRANVOX_WARNING_FLAGS})
        if(GRANVOX_WERROR)
            list(APPEND _flags -Werror)
            # GCC 12/13 report false "potential null pointer dereference" from inside libstdc++
            # (std::string from istreambuf_iterator, boost::program_options value<std::string>),
            # even though those are system headers. Keep the warning, but do not fail on it.
            if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
                # Likewise -Wrestrict on std::string appends at -O3 (GCC bug 105329).
                list(APPEND _flags -Wno-error=null-dereference -Wno-error=restrict)
            endif()
        endif()
        target_compile_options("${target}" PRIVATE "$<$<COMPILE_LANGUAGE:CXX>:${_flags}>")
    elseif(MSVC)
        target_compile_options("${target}" PRIVATE /W4 $<$<BOOL:${GRANVOX_WERROR}>:/WX>)
    endif()
    target_compile_features("${target}" PRIVATE cxx_std_20)
    if(GRANVOX_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
        target_compile_options("${target}" PRIVATE -march=native) # this machine's instructions
    endif()
    if(ARG_QUICK AND GRANVOX_QUICK_TESTS)
        target_compile_options("${target}" PRIVATE -O0) # after the build type's flags: it wins
    endif()
    # CHOLMOD's supernodal factorisation, where it was found (top-level CMakeLists.txt).
    if(TARGET granvox_cholmod AND NOT _type STREQUAL "OBJECT_LIBRARY")
        target_link_libraries("${target}" PRIVATE granvox::cholmod)
    endif()
    if(TARGET granvox_instances AND NOT ARG_NO_INSTANCES AND NOT target STREQUAL "granvox_instances"
       AND NOT _type STREQUAL "OBJECT_LIBRARY")
        target_link_libraries("${target}" PRIVATE granvox::instances)
    endif()
endfunction()

# granvox_add_test(NAME <ctest-name> SOURCES <src>... [LIBRARIES <lib>...] [TIMEOUT <s>]
#                  [LABELS <label>...] [NO_INSTANCES])
#   One doctest executable from <src>... plus the shared doctest main (target
#   granvox_doctest_main, made in tests/CMakeLists.txt), linked with granvox::granvox,
#   granvox::io and doctest::doctest, with tests/ on the include path. The executable is
#   test_<ctest-name with / -> _>, e.g. NAME tensor/voigt -> test_tensor_voigt. The test runs
#   in the source tree root with GRANVOX_SOURCE_DIR (and GRANVOX_BIN when the CLI is built) set. Default TIMEOUT 600 s; every test gets the label "unit".
#   QUICK: the test's own code runs in seconds unoptimised (its heavy calls go to the compiled
#   instances): granvox_target_setup's QUICK, -O0 in the check tree.
function(granvox_add_test)
    cmake_parse_arguments(PARSE_ARGV 0 ARG "NO_INSTANCES;QUICK" "NAME;TIMEOUT" "SOURCES;LIBRARIES;LABELS")
    if(NOT ARG_NAME OR NOT ARG_SOURCES)
        message(FATAL_ERROR "granvox_add_test: NAME and SOURCES are required")
    endif()
    if(NOT TARGET granvox_doctest_main)
        message(FATAL_ERROR "granvox_add_test(${ARG_NAME}): the doctest main library "
                            "(granvox_doctest_main, from tests/CMakeLists.txt) does not exist yet")
    endif()
    if(NOT ARG_TIMEOUT)
        set(ARG_TIMEOUT 600)
    endif()

    string(REGEX REPLACE "[^A-Za-z0-9_]" "_" _exe "test_${ARG_NAME}")
    add_executable(${_exe} ${ARG_SOURCES})
    target_link_libraries(${_exe} PRIVATE
        granvox_doctest_main granvox::granvox granvox::io doctest::doctest ${ARG_LIBRARIES})
    # Shared test helpers: #include "support/configs.hpp" resolves against tests/.
    target_include_directories(${_exe} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
    set(_setup "")
    if(ARG_NO_INSTANCES)
        list(APPEND _setup NO_INSTANCES)
    endif()
    if(ARG_QUICK)
        list(APPEND _setup QUICK)
    endif()
    granvox_target_setup(${_exe} ${_setup})

    add_test(NAME "${ARG_NAME}" COMMAND ${_exe} WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    granvox_test_environment(_env)
    set_tests_properties("${ARG_NAME}" PROPERTIES
        ENVIRONMENT "${_env}" TIMEOUT ${ARG_TIMEOUT} LABELS "unit;${ARG_LABELS}")
endfunction()

# granvox_test_environment(<out-var>)
#   The ENVIRONMENT list every granvox test gets: GRANVOX_SOURCE_DIR (repo root) and GRANVOX_BIN
#   (CLI binary, only when the granvox_cli target exists — so call this after cli/ has been added).
function(granvox_test_environment out)
    set(_env "GRANVOX_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    if(TARGET granvox_cli)
        list(APPEND _env "GRANVOX_BIN=$<TARGET_FILE:granvox_cli>")
    endif()
    set(${out} "${_env}" PARENT_SCOPE)
endfunction()
