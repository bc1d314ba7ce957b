add_executable(chaintune_bench simulate_bench.cc lanes_bench.cc tune_bench.cc montecarlo_bench.cc)
target_link_libraries(chaintune_bench PRIVATE chaintune::workflow benchmark::benchmark)
target_compile_definitions(chaintune_bench PRIVATE CHAINTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           CHAINTUNE_BINARY="$<TARGET_FILE:chaintune>")
add_dependencies(chaintune_bench chaintune)

# The lanes engine's accuracy against the scalar path on random studies (docs/simulation.md, "Lanes engine").
add_executable(chaintune_lanes_accuracy lanes_accuracy.cc)
target_link_libraries(chaintune_lanes_accuracy PRIVATE chaintune::io)
target_compile_definitions(chaintune_lanes_accuracy PRIVATE CHAINTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(chaintune_lanes_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# Hand changes of the l_i against the nominal tuner's gains on unseen scenarios (docs/results.md, "Tuning").
add_executable(chaintune_hand_changes hand_changes.cc)
target_link_libraries(chaintune_hand_changes PRIVATE chaintune::io)
