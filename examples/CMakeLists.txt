# Example programs: physics computations on the library API (documented in docs/).
add_executable(pbc_ensemble pbc_ensemble.cpp)
target_link_libraries(pbc_ensemble PRIVATE granvox::granvox)
granvox_target_setup(pbc_ensemble)
add_executable(voxel_ensemble voxel_ensemble.cpp)
target_link_libraries(voxel_ensemble PRIVATE granvox::granvox)
granvox_target_setup(voxel_ensemble)
