# The fuzz harnesses (fuzz/harnesses.cpp): one libFuzzer program for every reader of user input,
# built by tools/fuzz.sh in a Clang tree with GRANVOX_FUZZ and GRANVOX_SANITIZE (docs/FUZZING.md).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRANVOX_FUZZ needs Clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
add_executable(granvox_fuzz harnesses.cpp)
target_include_directories(granvox_fuzz PRIVATE "${PROJECT_SOURCE_DIR}/cli")
target_link_libraries(granvox_fuzz PRIVATE granvox::io Boost::program_options)
granvox_target_setup(granvox_fuzz NO_INSTANCES)
target_compile_options(granvox_fuzz PRIVATE -fsanitize=fuzzer)
target_link_options(granvox_fuzz PRIVATE -fsanitize=fuzzer)
