# Example programs: physics computations on the library API (docs/EXAMPLES.md).

# The numbered series, a tutorial read in order: each one task, 2D and 3D from one template, run
# small by the test examples/series (tests/examples/series.test.sh) with its numbers checked.
# 00_tour is the README's library section (the test examples/readme checks that it is). Not
# QUICK: their hot loops run in the compiled instances, but an -O0 copy of an inline Eigen or
# scene function the example also uses wins at link time over the instances' own, and the series
# then ran 142 s instead of 30 s in the check tree (docs/BENCHMARKS.md, "Compile time and CI").
set(_granvox_series
    00_tour 01_anisotropy 02_periodic_packing 03_elastic_tensor 04_custom_policies 05_walls
    06_tessellation 07_spring_network 08_other_codes 09_lab_moduli 10_crystal_networks)
foreach(_ex IN LISTS _granvox_series)
    add_executable(${_ex} ${_ex}.cpp)
    target_link_libraries(${_ex} PRIVATE granvox::granvox)
    if(_ex MATCHES "^(0[12389]|10)_")
        target_link_libraries(${_ex} PRIVATE granvox::io)
    endif()
    granvox_target_setup(${_ex})
endforeach()

# `cmake --build build --target granvox_examples`: the whole series (docs/EXAMPLES.md).
add_custom_target(granvox_examples DEPENDS ${_granvox_series})

# Research programs: the ensembles behind the paper's figures (tools/*_figures.sh run them).
add_executable(pbc_ensemble pbc_ensemble.cpp)
target_link_libraries(pbc_ensemble PRIVATE granvox::granvox)
granvox_target_setup(pbc_ensemble)
add_executable(voxel_ensemble voxel_ensemble.cpp)
target_link_libraries(voxel_ensemble PRIVATE granvox::granvox)
granvox_target_setup(voxel_ensemble)
add_executable(tessellation tessellation.cpp)
target_link_libraries(tessellation PRIVATE granvox::granvox)
granvox_target_setup(tessellation)
add_executable(design design.cpp)
target_link_libraries(design PRIVATE granvox::granvox)
granvox_target_setup(design)
add_executable(rearrangements rearrangements.cpp)
target_link_libraries(rearrangements PRIVATE granvox::granvox)
granvox_target_setup(rearrangements)
