add_executable(chaintune_bench simulate_bench.cc lanes_bench.cc tune_bench.cc montecarlo_bench.cc)
target_link_libraries(chaintune_bench PRIVATE chaintune::io benchmark::benchmark)
target_compile_definitions(chaintune_bench PRIVATE CHAINTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           CHAINTUNE_BINARY="$<TARGET_FILE:chaintune>")
add_dependencies(chaintune_bench chaintune)
