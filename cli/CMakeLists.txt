# The granvox command line (one executable, git-style subcommands).
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
add_executable(granvox_cli main.cpp cmd_anisotropy.cpp cmd_convert.cpp cmd_crystals.cpp cmd_crystal_networks.cpp cmd_elastic_analysis.cpp cmd_elastic_fit.cpp cmd_random.cpp cmd_jam.cpp
    cmd_minimize.cpp cmd_moduli.cpp cmd_rearrangements.cpp cmd_run.cpp cmd_sweep.cpp
    cmd_tessellation.cpp cmd_voxel_modes.cpp)
set_target_properties(granvox_cli PROPERTIES OUTPUT_NAME granvox)
find_package(Threads REQUIRED)
target_link_libraries(granvox_cli PRIVATE granvox::io Boost::program_options Threads::Threads)
# MPI, when installed (libopenmpi-dev): `mpirun -np K granvox run` shares the members among the
# ranks (cli/member_queue.hpp). Without it `granvox run` refuses to run under mpirun. The C API
# only: no C++ bindings needed.
option(GRANVOX_WITH_MPI "Link the CLI with MPI where it is installed (granvox run across machines)" ON)
if(GRANVOX_WITH_MPI)
    find_package(MPI COMPONENTS C)
    if(MPI_C_FOUND)
        target_link_libraries(granvox_cli PRIVATE MPI::MPI_C)
        target_compile_definitions(granvox_cli PRIVATE GRANVOX_HAVE_MPI)
    endif()
endif()
granvox_target_setup(granvox_cli)
# One unity translation unit per six commands: the commands share their headers (Eigen, Boost,
# HDF5, JSON, the scenes), which each unit otherwise parses and instantiates again
# (docs/BENCHMARKS.md, "Compile time and CI").
set_target_properties(granvox_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
