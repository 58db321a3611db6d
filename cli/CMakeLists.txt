# The granvox command line (one executable, git-style subcommands).
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
add_executable(granvox_cli main.cpp cmd_anisotropy.cpp cmd_crystals.cpp cmd_random.cpp cmd_jam.cpp
    cmd_minimize.cpp cmd_moduli.cpp cmd_rearrangements.cpp cmd_run.cpp cmd_sweep.cpp
    cmd_tessellation.cpp cmd_voxel_modes.cpp)
set_target_properties(granvox_cli PROPERTIES OUTPUT_NAME granvox)
find_package(Threads REQUIRED)
target_link_libraries(granvox_cli PRIVATE granvox::io Boost::program_options Threads::Threads)
granvox_target_setup(granvox_cli)
# One unity translation unit per six commands: the commands share their headers (Eigen, Boost,
# HDF5, JSON, the scenes), which each unit otherwise parses and instantiates again
# (docs/BENCHMARKS.md, "Compile time and CI").
set_target_properties(granvox_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
