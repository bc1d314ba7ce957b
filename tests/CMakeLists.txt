include(GoogleTest)

# One test executable per module, linked as an outside user would link the library.
function(chaintune_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CHAINTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CHAINTUNE_BINARY="$<TARGET_FILE:chaintune>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

chaintune_test(control_tests SOURCES control/gains_test.cc control/lemma4_test.cc control/theorem5_test.cc
               control/ism_test.cc
               DEPS chaintune::sim Eigen3::Eigen)
chaintune_test(model_tests SOURCES model/target_test.cc model/disturbance_test.cc model/plant_test.cc
               DEPS chaintune::model)
chaintune_test(sim_tests SOURCES sim/simulator_test.cc sim/metrics_test.cc sim/remark7_test.cc
               sim/closed_form_test.cc sim/imperfections_test.cc sim/lanes_test.cc sim/kernel_test.cc
               DEPS chaintune::sim)
# Separate binary: it replaces the global operator new to count allocations.
chaintune_test(alloc_tests SOURCES sim/alloc_test.cc DEPS chaintune::sim)
chaintune_test(io_tests SOURCES io/study_file_test.cc io/sweep_test.cc io/document_test.cc io/fields_test.cc io/target_csv_test.cc io/columns_test.cc io/words_test.cc DEPS chaintune::io)
chaintune_test(workflow_tests SOURCES workflow/figure_test.cc workflow/sampled_test.cc workflow/sweep_rows_test.cc DEPS chaintune::workflow)
# Not a test: rewrites docs/study-file.md's key tables from the field lists (fields_test checks them).
add_executable(field_tables io/field_tables.cc)
target_link_libraries(field_tables PRIVATE chaintune::io)
chaintune_test(app_tests SOURCES app/cli_test.cc app/studies_test.cc app/hostile_test.cc app/safety_test.cc
               DEPS chaintune::workflow)
add_dependencies(app_tests chaintune)
chaintune_test(verify_tests SOURCES verify/routh_test.cc verify/probes_test.cc verify/verifier_test.cc
               DEPS chaintune::verify)
chaintune_test(tune_tests SOURCES tune/lower_bound_test.cc tune/search_test.cc tune/tuner_test.cc tune/objective_test.cc
               tune/population_test.cc tune/front_test.cc
               DEPS chaintune::tune)
chaintune_test(montecarlo_tests SOURCES montecarlo/statistics_test.cc montecarlo/engine_test.cc
               DEPS chaintune::montecarlo)
