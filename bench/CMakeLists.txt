# Benchmarks: each program prints its timings (and machine facts) and is documented in docs/BENCHMARKS.md.
foreach(name anisotropy design forces jam machine moduli pair_loop voxel)
    add_executable(bench_${name} ${name}.bench.cpp)
    target_link_libraries(bench_${name} PRIVATE granvox::granvox)
    granvox_target_setup(bench_${name} QUICK)
endforeach()
# The elastic analysis and the elastic fits read the crystal database (granvox::io).
foreach(name elastic_analysis elastic_fit)
    add_executable(bench_${name} ${name}.bench.cpp)
    target_link_libraries(bench_${name} PRIVATE granvox::io)
    granvox_target_setup(bench_${name} QUICK)
endforeach()
# Comparison of sparse factorisations (bench/factorisation.bench.cpp): the METIS ordering is used
# only here, and only where installed.
add_executable(bench_factorisation factorisation.bench.cpp)
target_link_libraries(bench_factorisation PRIVATE granvox::io)
granvox_target_setup(bench_factorisation QUICK)
find_path(GRANVOX_METIS_INCLUDE metis.h)
find_library(GRANVOX_METIS_LIB metis)
if(GRANVOX_METIS_INCLUDE AND GRANVOX_METIS_LIB)
    target_compile_definitions(bench_factorisation PRIVATE GRANVOX_HAVE_METIS)
    target_include_directories(bench_factorisation SYSTEM PRIVATE ${GRANVOX_METIS_INCLUDE})
    target_link_libraries(bench_factorisation PRIVATE ${GRANVOX_METIS_LIB})
endif()
# CHOLMOD comes with granvox::cholmod (granvox_target_setup) where it was found.
